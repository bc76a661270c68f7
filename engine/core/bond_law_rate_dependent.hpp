#pragma once
// Rate- and temperature-dependent bond (the discrepancy analysis' rate_dependence and
// temperature_dependence). A wrapper around another law (the paper's or the elastoplastic one): at
// construction, each bond's strengths (Cn, Cs, and with them the elastoplastic yield force) and its stiffness
// (E_i) are scaled by
//   strength:  s = (rate / rate_ref)^m_s  (1 + c_s (T - T_ref))
//   stiffness: k = (rate / rate_ref)^m_k  (1 + c_k (T - T_ref))
// The rate factor is a power law, the small-range form of the Eyring yield law of polyethylene (Hillmansen et
// al. 2000): a few % per decade, m of roughly 0.03 to 0.1 (docs/hdpe-facts.md). The temperature factor is
// linear, the room-temperature slope of HDPE's yield stress, about -0.5 to -1 % per degree C (Amjadi & Fatemi
// 2020).
// rate is the PHYSICAL (lab) strain rate from LawConditions (io::apply_test_conditions: the job's
// loading.physical_speed_mm_min over the gauge length); the numerical loading speed never enters. An unknown
// rate (0) is taken as the reference. The per-bond work is the wrapped law's: no cost in the hot loop.
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/core/bond_law_cohesive_brittle.hpp"
#include "engine/core/bond_law_elastoplastic.hpp"
#include "engine/core/material.hpp"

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
    if (c.physical_strain_rate_per_s > 0 && c.reference_strain_rate_per_s > 0) {
        const double x = c.physical_strain_rate_per_s / c.reference_strain_rate_per_s;
        f.strength = std::pow(x, m.rate_exponent_strength);  // power law (Eyring at small range)
        f.stiffness = std::pow(x, m.rate_exponent_stiffness);
    }
    const double dT = c.temperature_C - c.reference_temperature_C;
    const double ts =
        1.0 + m.temperature_coefficient_strength_per_C * dT;  // linear shift near room temperature
    const double tk = 1.0 + m.temperature_coefficient_stiffness_per_C * dT;
    if (!(ts > 0) || !(tk > 0))
        throw std::invalid_argument(
            "rate-dependent bond law: the temperature shift 1 + c (T - T_ref) is not positive at " +
            std::to_string(c.temperature_C) + " C");
    f.strength *= ts;
    f.stiffness *= tk;
    return f;
}

template <class Base, const char* Name>
struct RateDependentLaw : Base {
    static constexpr const char* name = Name;
    static typename Base::Constants constants(const Material& m, double ra, double rb,
                                              const Vec3& initial_direction) {
        return Base::constants(scaled_bond_material(m, rate_temperature_factors(m)), ra, rb,
                               initial_direction);
    }
};

inline constexpr char kRateDependentName[] = "rate-dependent";
inline constexpr char kElastoplasticRateDependentName[] = "elastoplastic+rate-dependent";
using RateDependentBrittleLaw = RateDependentLaw<CohesiveBrittleLaw<false>, kRateDependentName>;
using RateDependentElastoplasticLaw = RateDependentLaw<ElastoplasticLaw, kElastoplasticRateDependentName>;

}  // namespace gmdem
