// A hexagonal lattice is isotropic in stiffness but not in strength. Pulled along a row (0 deg) the bonds on
// the axis carry the whole strain and break at bond strain Cn/(2E); pulled across (90 deg) the most loaded
// bonds sit at 30 deg to the axis with normal strain eps (cos^2 30 - nu sin^2 30), nu = (1-alpha)/(3+alpha).
// Small-strain prediction of the strength ratio: 1 / (0.75 - 0.25 nu) = 1.435 for alpha = 0.3.
// The later anisotropy model (material MD/XMD) must not mistake this lattice effect for the material's.
#include <gtest/gtest.h>

#include "run_job_fixtures.hpp"

using gmdem::testing::run_summary;
using gmdem::testing::small_tensile_job;

TEST(LatticeOrientation, StrengthAcrossRowsExceedsAlongRowsAsLatticeTheory) {
    const auto along = run_summary(small_tensile_job(3e9, 1e9, 0));
    const auto across = run_summary(small_tensile_job(3e9, 1e9, 90));
    const double nu = 0.7 / 3.3;
    const double predicted = 1.0 / (0.75 - 0.25 * nu);
    const double ratio = across["peak_force_N"].get<double>() / along["peak_force_N"].get<double>();
    EXPECT_NEAR(ratio, predicted, 0.10 * predicted)
        << "0 deg " << along["peak_force_N"] << " N, 90 deg " << across["peak_force_N"] << " N";
    // Stiffness stays isotropic (see sheet_modulus_test); here only loosely, the strip is narrow.
    EXPECT_NEAR(across["initial_modulus_MPa"].get<double>() / along["initial_modulus_MPa"].get<double>(), 1.0,
                0.08);
}

TEST(LatticeOrientation, SixtyDegreeSymmetry) {
    // 30 deg and 90 deg are the same lattice direction relative to the axis (60 deg symmetry).
    const auto a30 = run_summary(small_tensile_job(3e9, 1e9, 30));
    const auto a90 = run_summary(small_tensile_job(3e9, 1e9, 90));
    EXPECT_NEAR(a30["peak_force_N"].get<double>() / a90["peak_force_N"].get<double>(), 1.0, 0.02);
}
