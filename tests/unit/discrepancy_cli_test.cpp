// gmdem discrepancy: a synthetic dataset file on the small strip writes the report, the overlays, the error
// table and the selected parameter set; bad input (an unknown dataset, effect or start set) is exit 2 before
// any run, with the pointer.
#include <gtest/gtest.h>

#include "cli_test_support.hpp"
#include "tests/synthetic/discrepancy_fixture.hpp"
#include "tests/synthetic/synthetic_hdpe.hpp"

namespace {

using namespace gmdem_test;
using nlohmann::json;

TEST(DiscrepancyCli, WritesReportOverlaysErrorsAndTheSelectedSet) {
    ScratchDir dir("discrepancy-ok");
    gmdem::testing::SyntheticHdpe h;
    h.rate_exponent = 0.06;
    const json dataset =
        gmdem::testing::synthetic_dataset(h, {{5, 23, "MD", 3}, {50, 23, "MD", 3}, {500, 23, "MD", 3}});
    const auto f = dir.write_json("job.json", gmdem::testing::discrepancy_job(dataset));
    const auto out = dir.path / "out";
    const auto r = run_cli({"discrepancy", f.string(), "--out", out.string(), "-j", "1"}, dir.path);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json report = json::parse(slurp(out / "result.json"));
    ASSERT_EQ(report["findings"].size(), 1u) << report["candidates"].dump(1);
    EXPECT_EQ(report["findings"][0]["effect"], "rate_dependence");
    const json overlays = json::parse(slurp(out / "overlays.json"));
    EXPECT_EQ(overlays["tests"].size(), dataset["tests"].size());
    EXPECT_EQ(json::parse(slurp(out / "parameter-set.json"))["parameters"]["bond_law"], "rate-dependent");
    const std::string csv = slurp(out / "errors.csv");
    EXPECT_EQ(csv.rfind("test,condition,", 0), 0u) << csv.substr(0, 80);
    EXPECT_NE(r.out.find("rate_dependence"), std::string::npos) << r.out;  // the findings table
}

TEST(DiscrepancyCli, BadInputIsExitTwoBeforeAnyRun) {
    ScratchDir dir("discrepancy-bad");
    const auto run = [&](const json& job) {
        return run_cli(
            {"discrepancy", dir.write_json("job.json", job).string(), "--out", (dir.path / "out").string()},
            dir.path);
    };
    auto r = run({{"kind", "discrepancy"}, {"dataset", "no-such-dataset"}});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("/dataset"), std::string::npos) << r.err;
    r = run({{"kind", "discrepancy"},
             {"dataset", "meidani2017-layfield-hdpe"},
             {"options", {{"effects", {"magic"}}}}});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("/options/effects/0"), std::string::npos) << r.err;
    r = run({{"kind", "discrepancy"},
             {"dataset", "meidani2017-layfield-hdpe"},
             {"options", {{"condition_gain_measure", "peaks"}}}});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("/options/condition_gain_measure"), std::string::npos) << r.err;
    r = run({{"kind", "discrepancy"}, {"dataset", "meidani2017-layfield-hdpe"}, {"start", "no-such-set"}});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("/start"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.path / "out"));
}

}  // namespace
