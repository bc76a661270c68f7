// A real two-point E_i sweep on the small strip through the in-process runner: the table's modulus is
// proportional to E_i (the paper's figure 6) within 5 %, and a child with an invalid value fails alone.
#include "engine/analysis/sweep.hpp"

#include <gtest/gtest.h>

#include "calibration_test_support.hpp"
#include "run_job_fixtures.hpp"

namespace {

using nlohmann::json;

TEST(SweepRealStrip, ModulusFollowsParticleModulus) {
    json base = gmdem::testing::small_tensile_job(3e9, 1e9);
    base["parameters"] = "meidani2017-hdpe";
    json spec = {{"kind", "sweep"},
                 {"base", base},
                 {"grid", {{"parameters.overrides.particle_modulus_Pa", {1.5e9, 3e9, 0.0}}}}};
    gmdem::analysis::InProcessRunnerOptions ro;
    ro.threads = 2;
    const json r = gmdem::analysis::run_sweep(spec, gmdem::testing::offline_preparer(),
                                              gmdem::analysis::in_process_child_runner(ro));
    EXPECT_EQ(r["succeeded"], 2);
    EXPECT_EQ(r["failed"], 1);
    const auto& cols = r["table"]["columns"];
    std::size_t mod = 0, status = 0;
    for (std::size_t i = 0; i < cols.size(); ++i) {
        if (cols[i] == "initial_modulus_MPa") mod = i;
        if (cols[i] == "status") status = i;
    }
    const auto& rows = r["table"]["rows"];
    EXPECT_EQ(rows[2][status], "failed");
    const double ratio = rows[1][mod].get<double>() / rows[0][mod].get<double>();
    EXPECT_NEAR(ratio / 2.0, 1.0, 0.05) << rows.dump();
}

}  // namespace
