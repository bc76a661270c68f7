// A one-layer hexagonal sheet in uniaxial tension against lattice theory. For a triangular lattice of
// normal springs Kn and shear springs Ks = alpha Kn with blocked rotations, the affine strain energy gives
// lambda = sqrt(3)/4 (Kn - Ks), mu = sqrt(3)/4 (Kn + Ks), so the in-plane (2-D) Young's modulus is
//   E_2D = 2 sqrt(3) Kn (1 + alpha) / (3 + alpha)   [N/m]   and Poisson's ratio (1 - alpha) / (3 + alpha).
// The lattice is isotropic in elasticity, so 0 and 90 degree orientations must agree.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/protocol/loading.hpp"
#include "engine/protocol/tensile.hpp"
#include "engine/specimen/build.hpp"
#include "physics_fixtures.hpp"

using namespace gmdem;
using namespace gmdem::testing;

namespace {

struct SheetResponse {
    double force_per_width_N_m = 0;  // per effective width (spheres x cell area / length in the gauge)
    double gauge_strain = 0;
    double lateral_strain = 0;
};

SheetResponse pull_sheet(double angle_deg, double alpha, double strain) {
    nlohmann::json sj = {{"shape", "rectangle"},
                         {"sphere_diameter_mm", 0.3},
                         {"layers", 1},
                         {"width_mm", 4.5},
                         {"length_mm", 27},
                         {"grip_length_mm", 3},
                         {"lattice_angle_deg", angle_deg}};
    specimen::Specimen s = specimen::build_specimen("tensile", sj);
    Material m = paper_material();
    m.stiffness_ratio = alpha;
    m.normal_cohesion_Pa = m.shear_cohesion_Pa = 1e13;  // elastic only
    SimulationOptions o;
    o.local_damping = 0.7;  // strong damping: a static answer sooner
    PaperModel sim(m, s, o);
    protocol::TensileDriver driver(s);
    protocol::LoadingOptions lo;
    lo.speed_m_s = 0.02;
    lo.ramp_fraction = 0.2;
    lo.max_travel_m = strain * s.gauge_length;
    lo.stop_force_fraction = 0;
    const auto r = protocol::run_loading(sim, driver, lo, {});
    // Effective width: spheres whose centre lies between the gauge marks, times the cell area, per length.
    const double xa = -0.25 * 27e-3, xb = 0.25 * 27e-3;
    std::size_t n_mid = 0;
    double ymin_a = 1e9, ymax_a = -1e9, ymin_b = 1e9, ymax_b = -1e9;
    const auto& p = sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (s.x[i] >= xa && s.x[i] < xb) ++n_mid;
        if (std::abs(s.x[i]) < 0.3e-3) {
            ymin_a = std::min(ymin_a, s.y[i]);
            ymax_a = std::max(ymax_a, s.y[i]);
        }
        if (std::abs(p.x0[i]) < 0.3e-3) {
            ymin_b = std::min(ymin_b, p.y[i]);
            ymax_b = std::max(ymax_b, p.y[i]);
        }
    }
    const double cell = std::sqrt(3.0) / 2 * 0.3e-3 * 0.3e-3;
    const double width_eff = static_cast<double>(n_mid) * cell / (xb - xa);
    SheetResponse out;
    out.force_per_width_N_m = r.curve.back().force_N / width_eff;
    out.gauge_strain = r.curve.back().gauge_strain;
    out.lateral_strain = (ymax_b - ymin_b) / (ymax_a - ymin_a) - 1;
    return out;
}

double e2d_theory(double alpha) {
    const double kn = 3.0e9 * 0.15e-3;  // E r
    return 2 * std::sqrt(3.0) * kn * (1 + alpha) / (3 + alpha);
}

}  // namespace

TEST(HexSheet, InPlaneModulusMatchesLatticeTheoryAlongRows) {
    const SheetResponse r = pull_sheet(0, 0.3, 0.002);
    const double e2d = r.force_per_width_N_m / r.gauge_strain;
    EXPECT_NEAR(e2d / e2d_theory(0.3), 1.0, 0.02) << "E_2D = " << e2d << " N/m";
}

TEST(HexSheet, InPlaneModulusIsIsotropic) {
    const SheetResponse r0 = pull_sheet(0, 0.3, 0.002);
    const SheetResponse r90 = pull_sheet(90, 0.3, 0.002);
    const double e0 = r0.force_per_width_N_m / r0.gauge_strain,
                 e90 = r90.force_per_width_N_m / r90.gauge_strain;
    EXPECT_NEAR(e90 / e0, 1.0, 0.03);
    EXPECT_NEAR(e90 / e2d_theory(0.3), 1.0, 0.03);
}

TEST(HexSheet, PoissonRatioMatchesLatticeTheory) {
    for (double alpha : {0.0, 0.3}) {
        const SheetResponse r = pull_sheet(0, alpha, 0.002);
        const double nu = -r.lateral_strain / r.gauge_strain;
        EXPECT_NEAR(nu, (1 - alpha) / (3 + alpha), 0.03) << "alpha = " << alpha;
    }
}
