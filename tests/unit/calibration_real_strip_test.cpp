// One real calibration on the small strip (3 mm x 12 mm, one layer of 0.3 mm spheres, 2 m/s): the targets
// come from a run at E_i = 2e9 Pa, Cn = Cs = 0.7e9 Pa; the calibration starts from the paper's Table 3
// point (3e9 / 1e9) and must recover both within 2 % (an independent check: the start is elsewhere).
#include "engine/analysis/calibration.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "calibration_test_support.hpp"
#include "run_job_fixtures.hpp"

namespace {

using nlohmann::json;

TEST(CalibrationRealStrip, RecoversKnownParametersFromTheirOwnTargets) {
    gmdem::analysis::InProcessRunnerOptions ro;
    ro.threads = 2;
    const auto runner = gmdem::analysis::in_process_child_runner(ro);
    const json truth = runner(gmdem::testing::small_tensile_job(2e9, 0.7e9), "truth");
    const double t_mm = truth["specimen"]["nominal_thickness_mm"].get<double>();

    json spec = {{"kind", "calibration"},
                 {"label", "strip recovers 2e9 / 0.7e9"},
                 {"base", gmdem::testing::small_tensile_job(3e9, 1e9)},
                 {"targets",
                  {{"yield_strength_kN_per_m", truth["yield_strength_kN_per_m"]},
                   {"elongation_at_yield", truth["elongation_at_yield"]},
                   {"thickness_mm", t_mm}}},
                 {"tolerances", {{"modulus_relative", 0.005}, {"yield_strength_relative", 0.005}}}};
    const json r = gmdem::analysis::run_calibration(spec, gmdem::testing::offline_preparer(), runner);
    ASSERT_EQ(r["status"], "converged");
    const double E = r["parameters"]["particle_modulus_Pa"].get<double>();
    const double C = r["parameters"]["normal_cohesion_Pa"].get<double>();
    std::printf("recovered E_i = %.5g Pa (%.2f %%), Cn = Cs = %.5g Pa (%.2f %%), %d runs, %.1f s\n", E,
                100 * (E / 2e9 - 1), C, 100 * (C / 0.7e9 - 1),
                r["provenance"]["iterations"]["runs"].get<int>(),
                r["provenance"]["wall_seconds"].get<double>());
    for (const auto& s : r["searches"])
        for (const auto& p : s["points"])
            std::printf("  %s round %d: %.5g -> %.5g (%+.3f %%) %s\n",
                        s["parameter"].get<std::string>().c_str(), s["round"].get<int>(),
                        p["parameter"].get<double>(), p["response"].get<double>(),
                        100 * p["relative_error"].get<double>(), p["step"].get<std::string>().c_str());
    EXPECT_NEAR(E / 2e9, 1.0, 0.02);
    EXPECT_NEAR(C / 0.7e9, 1.0, 0.02);
    EXPECT_EQ(r["parameters"]["shear_cohesion_Pa"], r["parameters"]["normal_cohesion_Pa"]);
    EXPECT_TRUE(r["specimen_targets"]["modulus_from_secant"].get<bool>());
    EXPECT_LE(r["provenance"]["iterations"]["runs"].get<int>(), 12);
}

TEST(CalibrationRealStrip, GivenModulusAndProportionalThicknessScaling) {
    // The same truth, stated for a sheet five times thicker: forces per width scale, the modulus does not.
    gmdem::analysis::InProcessRunnerOptions ro;
    ro.threads = 2;
    const auto runner = gmdem::analysis::in_process_child_runner(ro);
    const json truth = runner(gmdem::testing::small_tensile_job(2e9, 0.7e9), "truth");
    const double t_mm = truth["specimen"]["nominal_thickness_mm"].get<double>();
    json spec = {{"kind", "calibration"},
                 {"base", gmdem::testing::small_tensile_job(3e9, 1e9)},
                 {"targets",
                  {{"yield_strength_kN_per_m", 5 * truth["yield_strength_kN_per_m"].get<double>()},
                   {"elongation_at_yield", truth["elongation_at_yield"]},
                   {"modulus_MPa", truth["initial_modulus_MPa"]},
                   {"thickness_mm", 5 * t_mm}}},
                 {"tolerances", {{"modulus_relative", 0.005}, {"yield_strength_relative", 0.005}}}};
    const json r = gmdem::analysis::run_calibration(spec, gmdem::testing::offline_preparer(), runner);
    ASSERT_EQ(r["status"], "converged");
    EXPECT_NEAR(r["specimen_targets"]["thickness_factor"].get<double>(), 0.2, 1e-9);
    EXPECT_EQ(r["specimen_targets"]["modulus_metric"], "initial");
    const double E = r["parameters"]["particle_modulus_Pa"].get<double>();
    const double C = r["parameters"]["normal_cohesion_Pa"].get<double>();
    std::printf("recovered (given modulus) E_i = %.5g Pa (%.2f %%), Cn = Cs = %.5g Pa (%.2f %%), %d runs\n",
                E, 100 * (E / 2e9 - 1), C, 100 * (C / 0.7e9 - 1),
                r["provenance"]["iterations"]["runs"].get<int>());
    EXPECT_NEAR(E / 2e9, 1.0, 0.02);
    EXPECT_NEAR(C / 0.7e9, 1.0, 0.02);
}

}  // namespace
