#pragma once
// Anisotropic bond (the discrepancy analysis' anisotropy). HDPE sheet is stronger along its machine
// direction (MD) than across it (XMD) (Xue et al. 2013; GRI-GM13 lists MD and XMD separately;
// docs/hdpe-facts.md). A wrapper around another law:
// each bond's stiffness (E_i) and strengths (Cn, Cs) are scaled at construction by
//   s = 1 + a cos(2 theta),   cos(2 theta) = (d_MD^2 - d_XMD^2) / |d|^2
// for the bond's initial direction d, so an in-plane bond at angle theta to the MD gets exactly 1 + a cos(2
// theta) (MD bonds 1 + a, XMD bonds 1 - a, 45 degrees 1) and a through-thickness bond (d along z) is
// unscaled: the mean over in-plane directions is 1. a_stiffness = anisotropy_stiffness, a_strength =
// anisotropy_strength. The MD is at LawConditions::machine_direction_rad from the specimen's x axis (the
// pulling axis); when the direction is not known the law applies its mean (no scaling). Read a together with
// the specimen's lattice_angle_deg: the hexagonal lattice is itself anisotropic in strength (pulled along its
// rows vs across them, 0 vs 90 degrees, the strengths differ by ~1.44x, measured in
// tests/unit/lattice_anisotropy_test.cpp), so a fitted a is the material's MD/XMD contrast only for a fixed
// lattice angle, and the same a gives different macroscopic ratios at different lattice angles. Per-bond
// constants differ, so the model keeps one constants record per bond (more memory traffic per step).
#include <cmath>

#include "engine/core/bond_law_cohesive_brittle.hpp"
#include "engine/core/bond_law_elastoplastic.hpp"
#include "engine/core/bond_law_rate_dependent.hpp"
#include "engine/core/material.hpp"
#include "engine/core/parameter_declaration.hpp"

namespace gmdem {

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
        const double c2 = machine_direction_cos2(m.conditions, initial_direction);
        const BondScaleFactors f{1.0 + m.anisotropy_strength * c2,
                                 1.0 + m.anisotropy_stiffness * c2};  // 1 + a cos 2theta
        return Base::constants(scaled_bond_material(m, f), ra, rb, initial_direction);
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
