#pragma once
// Rate- and temperature-dependent bond (the discrepancy analysis' rate_dependence and
// temperature_dependence). A wrapper around another law (the paper's or the elastoplastic one): at
// construction, each bond's strengths (Cn, Cs, and with them the elastoplastic yield and draw forces) and its
// stiffness (E_i) are scaled by
//   strength:  s = (rate / rate_ref)^m_s  (1 + c_s (T - T_ref))      rate_law "power" (the default)
//              s = T asinh(x) / (T_ref asinh(x_ref))                 rate_law "eyring" (eyring_strength.hpp)
//   stiffness: k = (rate / rate_ref)^m_k  (1 + c_k (T - T_ref))
// The power law is the small-range form of the Eyring yield law of polyethylene (Hillmansen et al. 2000): a
// few % per decade, m of roughly 0.03 to 0.1 (docs/hdpe-facts.md); the Eyring form has the same m and c at
// the reference and couples rate and temperature through one activation energy. The temperature factor of
// the power form is linear, the room-temperature slope of HDPE's yield stress, about -0.5 to -1 % per degree
// C (Amjadi & Fatemi 2020).
// rate is the PHYSICAL (lab) strain rate from LawConditions (io::apply_test_conditions: the job's
// loading.physical_speed_mm_min over the gauge length); the numerical loading speed never enters. An unknown
// rate (0) is taken as the reference. The per-bond work is the wrapped law's: no cost in the hot loop.
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/core/bond_law_cohesive_brittle.hpp"
#include "engine/core/bond_law_elastoplastic.hpp"
#include "engine/core/eyring_strength.hpp"
#include "engine/core/material.hpp"
#include "engine/core/parameter_declaration.hpp"

namespace gmdem {

struct BondScaleFactors {
    double strength = 1;   // on Cn, Cs
    double stiffness = 1;  // on E_i (hence Kn, Ks, Kr)
};

// The material a wrapped law sees: strengths and modulus multiplied by the factors.
inline Material scaled_bond_material(const Material& m, const BondScaleFactors& f) {
    Material s = m;
    s.particle_modulus_Pa *= f.stiffness;
    s.normal_cohesion_Pa *= f.strength;
    s.shear_cohesion_Pa *= f.strength;
    return s;
}

inline BondScaleFactors rate_temperature_factors(const Material& m) {
    const LawConditions& c = m.conditions;
    BondScaleFactors f;
    const bool rate_known = c.physical_strain_rate_per_s > 0 && c.reference_strain_rate_per_s > 0;
    const double x = rate_known ? c.physical_strain_rate_per_s / c.reference_strain_rate_per_s : 1.0;
    if (rate_known) f.stiffness = std::pow(x, m.rate_exponent_stiffness);
    const double dT = c.temperature_C - c.reference_temperature_C;
    const double tk = 1.0 + m.temperature_coefficient_stiffness_per_C * dT;
    double ts = 1.0;
    if (m.rate_law == RateLaw::Eyring) {
        f.strength =
            eyring_strength_factor(x, c.temperature_C, m.rate_exponent_strength,
                                   m.temperature_coefficient_strength_per_C, c.reference_temperature_C);
    } else {
        if (rate_known)
            f.strength = std::pow(x, m.rate_exponent_strength);    // power law (Eyring at small range)
        ts = 1.0 + m.temperature_coefficient_strength_per_C * dT;  // linear shift near room temperature
    }
    if (!(ts > 0) || !(tk > 0) || !(f.strength > 0))
        throw std::invalid_argument(
            "rate-dependent bond law: the temperature shift 1 + c (T - T_ref) is not positive at " +
            std::to_string(c.temperature_C) + " C");
    f.strength *= ts;
    f.stiffness *= tk;
    return f;
}

// What the rate and temperature scaling reads; each default leaves the wrapped law unscaled.
inline std::vector<ParameterDeclaration> rate_dependent_parameters() {
    return {
        {.name = "rate_law",
         .type = ParameterDeclaration::Type::Choice,
         .description =
             "rate-dependent: how strength leaves the reference. power: (rate / rate_ref)^m (1 + c "
             "(T - T_ref)); eyring: the Eyring yield law with that m and c at the reference "
             "(engine/core/eyring_strength.hpp).",
         .default_value = "power",
         .choices = {"power", "eyring"},
         .store =
             [](Material& m, const ParameterValue& v) {
                 m.rate_law = std::get<std::string>(v) == "eyring" ? RateLaw::Eyring : RateLaw::Power;
             }},
        {.name = "rate_exponent_strength",
         .description = "rate-dependent: m in strength x (rate / reference_strain_rate_per_s)^m, rate = the "
                        "physical (lab) strain rate; under eyring the sensitivity at the reference, below 1.",
         .default_value = 0.0,
         .range = {at_least(0), at_most(1)},
         .store = field(&Material::rate_exponent_strength)},
        {.name = "rate_exponent_stiffness",
         .description = "rate-dependent: m in stiffness (particle_modulus_Pa) x (rate / "
                        "reference_strain_rate_per_s)^m.",
         .default_value = 0.0,
         .range = {at_least(0), at_most(1)},
         .store = field(&Material::rate_exponent_stiffness)},
        {.name = "reference_strain_rate_per_s",
         .unit = "1/s",
         .description = "rate-dependent: strain rate at which the other parameters hold (0.025 /s: D6693, 50 "
                        "mm/min over 33 mm).",
         .default_value = 0.025,
         .range = {above(0), at_most(1e6)},
         .valid = {above(0)},
         .store =
             [](Material& m, const ParameterValue& v) {
                 m.conditions.reference_strain_rate_per_s = std::get<double>(v);
             }},
        {.name = "temperature_coefficient_strength_per_C",
         .unit = "1/C",
         .description =
             "rate-dependent: c in strength x (1 + c (T - reference_temperature_C)); HDPE about -0.005 "
             "to -0.01.",
         .default_value = 0.0,
         .range = {at_least(-0.05), at_most(0.05)},
         .store = field(&Material::temperature_coefficient_strength_per_C)},
        {.name = "temperature_coefficient_stiffness_per_C",
         .unit = "1/C",
         .description = "rate-dependent: c in stiffness x (1 + c (T - reference_temperature_C)).",
         .default_value = 0.0,
         .range = {at_least(-0.05), at_most(0.05)},
         .store = field(&Material::temperature_coefficient_stiffness_per_C)},
        {.name = "reference_temperature_C",
         .unit = "C",
         .description = "rate-dependent: temperature at which the other parameters hold.",
         .default_value = 23.0,
         .range = {at_least(-100), at_most(300)},
         .store =
             [](Material& m, const ParameterValue& v) {
                 m.conditions.reference_temperature_C = std::get<double>(v);
             }},
    };
}

// The one factor a law's conditions apply to every bond's stiffness (1 where they apply none, or one per
// bond); the spheres' masses take it where mass_follows_bond_stiffness is set
// (engine/core/simulation_impl.hpp).
template <class Law>
double uniform_stiffness_factor(const Material& m) {
    if constexpr (requires { Law::own_uniform_stiffness_factor(m); })
        return Law::own_uniform_stiffness_factor(m);
    else
        return 1.0;
}

template <class Base, const char* Name>
struct RateDependentLaw : Base {
    static constexpr const char* name = Name;
    static std::vector<ParameterDeclaration> parameters() {
        return joined(parameters_of<Base>(), rate_dependent_parameters());
    }
    static typename Base::Constants constants(const Material& m, double ra, double rb,
                                              const Vec3& initial_direction) {
        return Base::constants(scaled_bond_material(m, rate_temperature_factors(m)), ra, rb,
                               initial_direction);
    }
    static double own_uniform_stiffness_factor(const Material& m) {
        return rate_temperature_factors(m).stiffness * uniform_stiffness_factor<Base>(m);
    }
};

inline constexpr char kRateDependentName[] = "rate-dependent";
inline constexpr char kElastoplasticRateDependentName[] = "elastoplastic+rate-dependent";
using RateDependentBrittleLaw = RateDependentLaw<CohesiveBrittleLaw<false>, kRateDependentName>;
using RateDependentElastoplasticLaw = RateDependentLaw<ElastoplasticLaw, kElastoplasticRateDependentName>;

}  // namespace gmdem
