// gmdem sweep: the small example writes table.csv (one row per child) and result.json; a child that
// cannot run fails alone (exit 1, its row says why); bad input is exit 2.
#include <gtest/gtest.h>

#include "cli_test_support.hpp"

namespace {

using namespace gmdem_test;
using nlohmann::json;

TEST(SweepCli, SmallExampleWritesTheTable) {
    ScratchDir dir("sweep-ok");
    const auto out = dir.path / "out";
    const auto r =
        run_cli({"sweep", (kExamples / "sweep-small.json").string(), "--out", out.string(), "-j", "2", "-q"},
                dir.path);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto csv = lines(slurp(out / "table.csv"));
    ASSERT_EQ(csv.size(), 4u);
    EXPECT_EQ(
        csv[0].rfind("parameters.overrides.particle_modulus_Pa,peak_force_N,yield_strength_kN_per_m,", 0), 0u)
        << csv[0];
    for (std::size_t i = 1; i < csv.size(); ++i)
        EXPECT_NE(csv[i].find(",succeeded,"), std::string::npos) << csv[i];
    const json result = json::parse(slurp(out / "result.json"));
    EXPECT_EQ(result["succeeded"], 3);
    EXPECT_EQ(result["children"].size(), 3u);
}

TEST(SweepCli, AFailingChildFailsAloneAndBadInputIsExitTwo) {
    ScratchDir dir("sweep-fail");
    json sweep = json::parse(slurp(kExamples / "sweep-small.json"));
    sweep["grid"] = {{"parameters.overrides.particle_modulus_Pa", {3e9, -1}}};
    const auto f = dir.write_json("sweep.json", sweep);
    auto r = run_cli({"sweep", f.string(), "--out", (dir.path / "out").string(), "-j", "2", "-q"}, dir.path);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    const auto csv = lines(slurp(dir.path / "out" / "table.csv"));
    ASSERT_EQ(csv.size(), 3u);
    EXPECT_NE(csv[1].find(",succeeded,"), std::string::npos) << csv[1];
    EXPECT_NE(csv[2].find(",failed,"), std::string::npos) << csv[2];

    json bad = json::parse(slurp(kExamples / "sweep-small.json"));
    bad["overrides"] = {{{"loading.numerical_speed_mm_s", 100}}};  // both overrides and grid
    r = run_cli({"sweep", dir.write_json("bad.json", bad).string(), "--out", (dir.path / "out2").string()},
                dir.path);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.path / "out2"));
}

}  // namespace
