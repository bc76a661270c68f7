#pragma once
// Micro-parameters of the bonded-sphere model (the paper's Table 1), SI units. Each parameter is declared
// once, with its default and range, in engine/core/shared_parameters.cpp or its law's header; the
// initializers here are those defaults (tests/unit/parameter_declarations_test.cpp compares them).
#include <functional>
#include <map>
#include <string>

namespace gmdem {

// Reference area of a bond for its strengths (eqs. 10-11).
enum class AdhesionArea {
    Yade,   // A = min(rA, rB)^2: what YADE's Ip2_CohFrictMat_CohFrictMat_CohFrictPhys computes
    Paper,  // A = pi min(rA, rB)^2: what the paper writes under eq. 11
};

// What the anisotropic law's cos(2 theta) is taken of (bond_law_anisotropic.hpp).
enum class AnisotropyForm {
    Bond,      // each bond's initial direction: a fabric, bonds of one specimen scaled differently
    Specimen,  // the test's pulling axis: every bond of an MD test x (1 + a), of an XMD test x (1 - a)
};

// How the rate-dependent law extrapolates its strength from the reference (bond_law_rate_dependent.hpp).
enum class RateLaw {
    Power,   // (rate / rate_ref)^m (1 + c (T - T_ref))
    Eyring,  // the Eyring yield law with the same m and c at the reference (eyring_strength.hpp)
};

// Conditions of the physical test a law may read (bond laws that do not read them ignore them). Filled per
// job by io::apply_test_conditions (engine/io/test_conditions.hpp); the references come from the parameter
// set.
struct LawConditions {
    double physical_strain_rate_per_s =
        0;  // lab strain rate of the test; 0 = unknown (laws use the reference)
    // D6693: 50 mm/min over the 33 mm yield gauge (docs/hdpe-facts.md)
    double reference_strain_rate_per_s = 0.025;
    double temperature_C = 23;
    double reference_temperature_C = 23;
    double machine_direction_rad = 0;  // angle of the sheet's machine direction from the specimen's x axis
    bool direction_known = false;      // false: anisotropic laws apply their orientation mean (no effect)
    bool pulled_along_x = false;       // a tensile test, pulled along x (the anisotropic law's specimen form)
    bool operator==(const LawConditions&) const = default;
};

struct Material {
    std::string bond_law = "cohesive-brittle";
    double particle_modulus_Pa = 0;  // E_i
    double density_kg_m3 = 0;
    double friction_angle_rad = 0;  // phi_micro
    double stiffness_ratio = 0.3;   // alpha = Ks / Kn
    double normal_cohesion_Pa = 0;  // Cn
    double shear_cohesion_Pa = 0;   // Cs (C_T in the paper)
    AdhesionArea adhesion_area = AdhesionArea::Yade;
    bool avoid_granular_ratcheting =
        true;                            // YADE's shear kinematics flag (contact_kinematics.hpp), default on
    bool rotations = false;              // particle rotations (blocked in the paper)
    bool moment_transfer = false;        // rolling/twisting moments carried by bonds
    double rolling_stiffness_beta = 0;   // beta_r in eq. 9
    double twisting_stiffness_beta = 0;  // same form for twisting
    bool mass_follows_bond_stiffness = false;  // masses x the one stiffness factor a test's conditions apply

    // Model extensions (docs/model.md, Bond laws); each default leaves the paper's law unchanged.
    // elastoplastic (bond_law_elastoplastic.hpp):
    double yield_fraction = 1.0;   // Fy = yield_fraction Cn A
    double hardening_ratio = 0.0;  // post-yield slope of the bond's force-elongation curve / Kn (< 0 softens)
    double ultimate_plastic_strain = 0.0;  // post-yield plastic elongation at break / (rA + rB)
    double nonlinearity_exponent = 1.0;    // n of Jeon & Yoo's pre-yield curve (1 = linear)
    double draw_fraction = 1.0;            // draw force / yield force after the yield drop (1: none)
    double yield_drop_strain = 0.0;        // elongation past yield / (rA + rB) the drop spans
    double hardening_onset_strain = 0.0;   // elongation past yield / (rA + rB) where hardening starts
    // rate-dependent (bond_law_rate_dependent.hpp): s = (rate / rate_ref)^m (1 + c (T - T_ref))
    RateLaw rate_law = RateLaw::Power;
    double rate_exponent_strength = 0.0;
    double rate_exponent_stiffness = 0.0;
    double temperature_coefficient_strength_per_C = 0.0;
    double temperature_coefficient_stiffness_per_C = 0.0;
    // anisotropic (bond_law_anisotropic.hpp): s = 1 + a cos(2 theta), theta = bond angle to the machine
    // direction
    double anisotropy_stiffness = 0.0;
    double anisotropy_strength = 0.0;
    AnisotropyForm anisotropy_form = AnisotropyForm::Bond;

    // Numbers of laws declared without a field here, by name (law_parameter() in parameter_declaration.hpp).
    std::map<std::string, double, std::less<>> law_parameters;

    LawConditions conditions;
    bool operator==(const Material&) const = default;
};

}  // namespace gmdem
