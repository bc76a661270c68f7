// paper-block-d6693 geometry (see paper_block.hpp for how it was derived from the paper's counts).
#include "engine/specimen/paper_block.hpp"

#include <cmath>

namespace gmdem::specimen::paper_block {

double length_mm() {
    return kColumns * kReferenceDiameterMm;
}
double width_mm() {
    return kRows * kReferenceDiameterMm * std::sqrt(3.0) / 2.0;
}

LatticeSpec lattice_for(double length_m, double width_m, double sphere_diameter_m, double lattice_angle_rad,
                        int layers) {
    LatticeSpec spec;
    spec.sphere_diameter_m = sphere_diameter_m;
    spec.lattice_angle_rad = lattice_angle_rad;
    spec.layers = layers;
    // Cell-centred phase: rows alternate between d/4 and 3d/4 from the left edge (e2 shifts a row by d/2),
    // HCP B layers by d/2 + (d/4 | 3d/4), and rows sit h/2 (A) or h/2 + h/3 (B) above the bottom edge, so
    // no site is within d/4 of an edge along x or h/6 across: the count is free of round-off ties.
    spec.origin_x_m = -length_m / 2 + sphere_diameter_m / 4;
    spec.origin_y_m = -width_m / 2 + sphere_diameter_m * std::sqrt(3.0) / 4;
    return spec;
}

}  // namespace gmdem::specimen::paper_block
