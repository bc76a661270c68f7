// The parameters every bond law reads: the paper's Table 1 and the model switches. A law's own parameters are
// in its header (parameter_declaration.hpp says how).
#include <numbers>

#include "engine/core/parameter_declaration.hpp"
#include "engine/core/simulation.hpp"

namespace gmdem {

const std::vector<ParameterDeclaration>& shared_parameters() {
    using Type = ParameterDeclaration::Type;
    static const std::vector<ParameterDeclaration> declarations = {
        {.name = "bond_law",
         .type = Type::Choice,
         .description = bond_law_description(),
         .default_value = "cohesive-brittle",
         .choices = bond_law_choices(),
         .store = field(&Material::bond_law)},
        {.name = "particle_modulus_Pa",
         .unit = "Pa",
         .description = "E_i: particle material modulus; Kn = 2 E_A r_A 2 E_B r_B / (2 E_A r_A + 2 E_B r_B).",
         .range = {above(0), at_most(1e13)},
         .valid = {above(0)},
         .store = field(&Material::particle_modulus_Pa)},
        {.name = "density_kg_m3",
         .unit = "kg/m^3",
         .description = "Particle density.",
         .range = {above(0), at_most(1e6)},
         .valid = {above(0)},
         .store = field(&Material::density_kg_m3)},
        {.name = "friction_angle_deg",
         .unit = "deg",
         .description = "phi_micro: inter-particle friction angle.",
         .default_value = 0.0,
         .range = {at_least(0), below(90)},
         .store =
             [](Material& m, const ParameterValue& v) {
                 m.friction_angle_rad = std::get<double>(v) * std::numbers::pi / 180.0;
             }},
        {.name = "stiffness_ratio",
         .description = "alpha = Ks / Kn.",
         .default_value = 0.3,
         .range = {at_least(0), at_most(10)},
         .store = field(&Material::stiffness_ratio)},
        {.name = "normal_cohesion_Pa",
         .unit = "Pa",
         .description = "Cn: normal (tensile) bond strength; the bond breaks when Fn exceeds Cn A.",
         .range = {at_least(0), at_most(1e13)},
         .store = field(&Material::normal_cohesion_Pa)},
        {.name = "shear_cohesion_Pa",
         .unit = "Pa",
         .description = "Cs (the paper's C_T): shear bond strength; the bond breaks when |Fs| exceeds Cs A.",
         .range = {at_least(0), at_most(1e13)},
         .store = field(&Material::shear_cohesion_Pa)},
        {.name = "adhesion_area",
         .type = Type::Choice,
         .description =
             "Reference area A of a bond. yade: A = min(R)^2 (YADE's code); paper: A = pi min(R)^2 (the "
             "paper's equation).",
         .default_value = "yade",
         .choices = {"yade", "paper"},
         .store =
             [](Material& m, const ParameterValue& v) {
                 m.adhesion_area =
                     std::get<std::string>(v) == "paper" ? AdhesionArea::Paper : AdhesionArea::Yade;
             }},
        {.name = "avoid_granular_ratcheting",
         .type = Type::Boolean,
         .description =
             "YADE's shear kinematics (Ig2_Sphere_Sphere_ScGeom.avoidGranularRatcheting, default true): the "
             "relative velocity that drives the shear increment is scaled by (rA + rB) / |d| and the lever "
             "arms are the radii. false: contact-point velocities.",
         .default_value = true,
         .store = field(&Material::avoid_granular_ratcheting)},
        {.name = "rotations",
         .type = Type::Boolean,
         .description = "Particle rotations (the paper blocks them).",
         .default_value = false,
         .store = field(&Material::rotations)},
        {.name = "moment_transfer",
         .type = Type::Boolean,
         .description = "Rolling/twisting moments carried by bonds.",
         .default_value = false,
         .store = field(&Material::moment_transfer)},
        {.name = "rolling_stiffness_beta",
         .description = "beta_r: Kr = beta_r ((rA + rB) / 2)^2 Ks.",
         .default_value = 0.0,
         .range = {at_least(0), at_most(1e6)},
         .store = field(&Material::rolling_stiffness_beta)},
        {.name = "twisting_stiffness_beta",
         .description = "beta_t: Kt = beta_t ((rA + rB) / 2)^2 Ks.",
         .default_value = 0.0,
         .range = {at_least(0), at_most(1e6)},
         .store = field(&Material::twisting_stiffness_beta)},
        {.name = "mass_follows_bond_stiffness",
         .type = Type::Boolean,
         .description =
             "Where a test's conditions scale every bond's stiffness by one factor k (rate-dependent; "
             "anisotropic in its specimen form), scale every sphere's mass by k too: the time step and the "
             "inertia at the numerical speed stay the unscaled model's, so the run is the unscaled run with "
             "its stiffness-borne forces x k. false: masses from density_kg_m3 alone. No effect on other "
             "laws.",
         .default_value = false,
         .store = field(&Material::mass_follows_bond_stiffness)},
    };
    return declarations;
}

}  // namespace gmdem
