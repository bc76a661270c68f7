// The paper's figures 6 and 7 as trends on a small strip: the macroscopic modulus is proportional to the
// particle modulus E_i (all stiffnesses scale with it, eq. 6); the peak force is proportional to Cn = Cs
// (strengths scale with it, eqs. 10-11, and the response up to failure is elastic); Cn leaves the modulus
// alone.
#include <gtest/gtest.h>

#include "run_job_fixtures.hpp"

using gmdem::testing::run_summary;
using gmdem::testing::small_tensile_job;

TEST(PaperFigure6, MacroscopicModulusProportionalToParticleModulus) {
    const auto a = run_summary(small_tensile_job(1.5e9, 0.5e9));
    const auto b = run_summary(small_tensile_job(3.0e9, 1.0e9));
    const double ratio = b["initial_modulus_MPa"].get<double>() / a["initial_modulus_MPa"].get<double>();
    EXPECT_NEAR(ratio, 2.0, 0.05 * 2.0);
}

TEST(PaperFigure7, PeakForceProportionalToCohesion) {
    const auto a = run_summary(small_tensile_job(3e9, 0.5e9));
    const auto b = run_summary(small_tensile_job(3e9, 1.0e9));
    const double ratio = b["peak_force_N"].get<double>() / a["peak_force_N"].get<double>();
    EXPECT_NEAR(ratio, 2.0, 0.05 * 2.0);
    EXPECT_GT(a["broken_bonds"].get<double>(), 0);
}

TEST(PaperFigure7, CohesionBarelyChangesTheModulus) {
    const auto a = run_summary(small_tensile_job(3e9, 0.5e9));
    const auto b = run_summary(small_tensile_job(3e9, 1.0e9));
    const double ea = a["initial_modulus_MPa"].get<double>(), eb = b["initial_modulus_MPa"].get<double>();
    EXPECT_NEAR(ea / eb, 1.0, 0.05);
}
