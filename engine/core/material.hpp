#pragma once
// Micro-parameters of the bonded-sphere model (the paper's Table 1), SI units.
#include <string>

namespace gmdem {

// Reference area of a bond for its strengths (eqs. 10-11).
enum class AdhesionArea {
    Yade,   // A = min(rA, rB)^2: what YADE's Ip2_CohFrictMat_CohFrictMat_CohFrictPhys computes
    Paper,  // A = pi min(rA, rB)^2: what the paper writes under eq. 11
};

struct Material {
    std::string bond_law = "cohesive-brittle";
    double particle_modulus_Pa = 0;  // E_i
    double density_kg_m3 = 0;
    double friction_angle_rad = 0;   // phi_micro
    double stiffness_ratio = 0.3;    // alpha = Ks / Kn
    double normal_cohesion_Pa = 0;   // Cn
    double shear_cohesion_Pa = 0;    // Cs (C_T in the paper)
    AdhesionArea adhesion_area = AdhesionArea::Yade;
    bool rotations = false;          // particle rotations (blocked in the paper)
    bool moment_transfer = false;    // rolling/twisting moments carried by bonds
    double rolling_stiffness_beta = 0;   // beta_r in eq. 9
    double twisting_stiffness_beta = 0;  // same form for twisting
};

}  // namespace gmdem
