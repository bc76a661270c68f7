#pragma once
// Anisotropic bond (the discrepancy analysis' anisotropy). HDPE sheet is stronger along its machine
// direction (MD) than across it (XMD) (Xue et al. 2013; GRI-GM13 lists MD and XMD separately;
// docs/hdpe-facts.md). A wrapper around another law:
// each bond's stiffness (E_i) and strengths (Cn, Cs) are scaled at construction by
//   s = 1 + a cos(2 theta),   cos(2 theta) = (d_MD^2 - d_XMD^2) / |d|^2
// for the bond's initial direction d (anisotropy_form "bond", the default), so an in-plane bond at angle
// theta to the MD gets exactly 1 + a cos(2 theta) (MD bonds 1 + a, XMD bonds 1 - a, 45 degrees 1) and a
// through-thickness bond (d along z) is unscaled: the mean over in-plane directions is 1. a_stiffness =
// anisotropy_stiffness, a_strength = anisotropy_strength. The MD is at LawConditions::machine_direction_rad
// from the specimen's x axis (the pulling axis); when the direction is not known the law applies its mean (no
// scaling). Read a together with the specimen's lattice_angle_deg: the hexagonal lattice is itself
// anisotropic in strength (pulled along its rows vs across them, 0 vs 90 degrees, the strengths differ by
// ~1.44x, measured in tests/unit/lattice_anisotropy_test.cpp), so a fitted a is the material's MD/XMD
// contrast only for a fixed lattice angle, and the same a gives different macroscopic ratios at different
// lattice angles; on a lattice whose bonds yield the contrast largely averages out. anisotropy_form
// "specimen" takes theta of the test's pulling axis instead: every bond of an MD test x (1 + a), of an XMD
// test x (1 - a), so a tensile curve scales as a whole and XMD/MD = (1 - a) / (1 + a) on any lattice (tests
// cut in two directions, not a fabric within one specimen). Per-bond constants differ, so the model keeps one
// constants record per bond (more memory traffic per step).
#include <cmath>

#include "engine/core/bond_law_cohesive_brittle.hpp"
#include "engine/core/bond_law_elastoplastic.hpp"
#include "engine/core/bond_law_rate_dependent.hpp"
#include "engine/core/material.hpp"
#include "engine/core/parameter_declaration.hpp"

namespace gmdem {

// cos(2 theta) of a tensile specimen's pulling axis (x) to the machine direction: 1 for MD, -1 for XMD; 0
// (the mean) when the direction is unknown or the test pulls along no axis (a puncture disc).
inline double pulling_axis_cos2(const LawConditions& c) {
    return c.direction_known && c.pulled_along_x ? std::cos(2.0 * c.machine_direction_rad) : 0.0;
}

// cos(2 theta) of a bond's direction to the machine direction; 0 (the mean) when unknown or degenerate.
inline double machine_direction_cos2(const LawConditions& c, const Vec3& d) {
    const double l2 = norm2(d);
    if (!c.direction_known || !(l2 > 0)) return 0;
    const double cs = std::cos(c.machine_direction_rad), sn = std::sin(c.machine_direction_rad);
    const double along = d.x * cs + d.y * sn, across = -d.x * sn + d.y * cs;
    return (along * along - across * across) / l2;
}

// What the machine-direction scaling reads; each default leaves the wrapped law isotropic.
inline std::vector<ParameterDeclaration> anisotropic_parameters() {
    return {
        {.name = "anisotropy_stiffness",
         .description = "anisotropic: a in bond stiffness x (1 + a cos(2 theta)), theta = bond angle to the "
                        "machine direction (conditions.direction). Read with specimen.lattice_angle_deg: the "
                        "lattice alone differs ~1.44x in strength between 0 and 90 deg.",
         .default_value = 0.0,
         .range = {above(-1), below(1)},
         .valid = {above(-1), below(1)},
         .store = field(&Material::anisotropy_stiffness)},
        {.name = "anisotropy_strength",
         .description = "anisotropic: a in bond strengths (Cn, Cs) x (1 + a cos(2 theta)).",
         .default_value = 0.0,
         .range = {above(-1), below(1)},
         .valid = {above(-1), below(1)},
         .store = field(&Material::anisotropy_strength)},
        {.name = "anisotropy_form",
         .type = ParameterDeclaration::Type::Choice,
         .description =
             "anisotropic: what theta is the angle of. bond: each bond's initial direction (a fabric; "
             "a tensile test's MD/XMD ratio then depends on the lattice and on how the bonds fail). "
             "specimen: the test's pulling axis, so every bond of an MD test is x (1 + a), of an "
             "XMD test x (1 - a), and a puncture disc (no pulling axis) x 1.",
         .default_value = "bond",
         .choices = {"bond", "specimen"},
         .store =
             [](Material& m, const ParameterValue& v) {
                 m.anisotropy_form =
                     std::get<std::string>(v) == "specimen" ? AnisotropyForm::Specimen : AnisotropyForm::Bond;
             }},
    };
}

template <class Base, const char* Name>
struct AnisotropicLaw : Base {
    static constexpr const char* name = Name;
    static std::vector<ParameterDeclaration> parameters() {
        return joined(parameters_of<Base>(), anisotropic_parameters());
    }
    static typename Base::Constants constants(const Material& m, double ra, double rb,
                                              const Vec3& initial_direction) {
        const double c2 = m.anisotropy_form == AnisotropyForm::Specimen
                              ? pulling_axis_cos2(m.conditions)
                              : machine_direction_cos2(m.conditions, initial_direction);
        const BondScaleFactors f{1.0 + m.anisotropy_strength * c2,
                                 1.0 + m.anisotropy_stiffness * c2};  // 1 + a cos 2theta
        return Base::constants(scaled_bond_material(m, f), ra, rb, initial_direction);
    }
    // The specimen form scales every bond of a test alike; the bond form, each by its own direction.
    static double own_uniform_stiffness_factor(const Material& m) {
        const double own = m.anisotropy_form == AnisotropyForm::Specimen
                               ? 1.0 + m.anisotropy_stiffness * pulling_axis_cos2(m.conditions)
                               : 1.0;
        return own * uniform_stiffness_factor<Base>(m);
    }
};

inline constexpr char kAnisotropicName[] = "anisotropic";
inline constexpr char kElastoplasticAnisotropicName[] = "elastoplastic+anisotropic";
inline constexpr char kRateDependentAnisotropicName[] = "rate-dependent+anisotropic";
inline constexpr char kElastoplasticRateDependentAnisotropicName[] =
    "elastoplastic+rate-dependent+anisotropic";
using AnisotropicBrittleLaw = AnisotropicLaw<CohesiveBrittleLaw<false>, kAnisotropicName>;
using AnisotropicElastoplasticLaw = AnisotropicLaw<ElastoplasticLaw, kElastoplasticAnisotropicName>;
using AnisotropicRateDependentLaw = AnisotropicLaw<RateDependentBrittleLaw, kRateDependentAnisotropicName>;
using AnisotropicRateDependentElastoplasticLaw =
    AnisotropicLaw<RateDependentElastoplasticLaw, kElastoplasticRateDependentAnisotropicName>;

}  // namespace gmdem
