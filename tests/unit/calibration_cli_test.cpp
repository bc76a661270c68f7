// gmdem calibrate: the small example converges and writes result.json + parameter-set.json; bad input is
// exit 2; a calibration that cannot converge is exit 1 with result.json holding the best point and why.
#include <gtest/gtest.h>

#include "cli_test_support.hpp"

namespace {

using namespace gmdem_test;
using nlohmann::json;

TEST(CalibrateCli, SmallExampleConverges) {
    ScratchDir dir("calibrate-ok");
    const auto out = dir.path / "out";
    const auto r = run_cli({"calibrate", (kExamples / "calibration-small.json").string(), "--out",
                            out.string(), "-j", "2", "-q"},
                           dir.path);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json result = json::parse(slurp(out / "result.json"));
    EXPECT_EQ(result["status"], "converged");
    EXPECT_LE(std::abs(result["final"]["yield_strength_kN_per_m"]["relative_error"].get<double>()), 0.01);
    EXPECT_LE(std::abs(result["final"]["modulus_MPa"]["relative_error"].get<double>()), 0.01);
    EXPECT_NEAR(result["specimen_targets"]["yield_strength_kN_per_m"].get<double>(), 22.0 * 0.3 / 1.5, 1e-9);
    const json set = json::parse(slurp(out / "parameter-set.json"));
    EXPECT_EQ(set["name"], "calibrated-small-strip");
    EXPECT_EQ(set["parameters"], result["parameters"]);
    EXPECT_EQ(json::parse(r.out)["status"], "converged");
}

TEST(CalibrateCli, BadInputIsExitTwo) {
    ScratchDir dir("calibrate-bad");
    json cal = json::parse(slurp(kExamples / "calibration-small.json"));
    cal["targets"].erase("thickness_mm");
    const auto f = dir.write_json("cal.json", cal);
    auto r = run_cli({"calibrate", f.string(), "--out", (dir.path / "out").string()}, dir.path);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("/targets"), std::string::npos) << r.err;
    r = run_cli(
        {"calibrate", (kExamples / "sweep-small.json").string(), "--out", (dir.path / "out").string()},
        dir.path);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.path / "out"));
}

TEST(CalibrateCli, NonConvergenceIsExitOneWithTheBestPoint) {
    ScratchDir dir("calibrate-fail");
    json cal = json::parse(slurp(kExamples / "calibration-small.json"));
    cal["max_iterations_per_parameter"] = 1;
    cal["tolerances"] = {{"modulus_relative", 1e-6}, {"yield_strength_relative", 1e-6}};
    const auto f = dir.write_json("cal.json", cal);
    const auto out = dir.path / "out";
    const auto r = run_cli({"calibrate", f.string(), "--out", out.string(), "-j", "2", "-q"}, dir.path);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    const json result = json::parse(slurp(out / "result.json"));
    EXPECT_EQ(result["status"], "failed");
    EXPECT_FALSE(result["reason"].get<std::string>().empty());
    EXPECT_TRUE(result["best"].is_object());
    EXPECT_FALSE(std::filesystem::exists(out / "parameter-set.json"));
}

}  // namespace
