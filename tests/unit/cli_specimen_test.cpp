// `gmdem specimen`: counts and tags of a job's specimen as JSON.
#include <gtest/gtest.h>

#include "cli_test_support.hpp"

namespace {

using namespace gmdem_test;
using nlohmann::json;

TEST(CliSpecimen, SmallTensileStrip) {
    ScratchDir scratch("specimen-tensile");
    const auto r = run_cli({"specimen", (kExamples / "tensile-small.json").string()}, scratch.path);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json s = json::parse(r.out);
    for (const char* key : {"particles", "bonds", "layers", "shape", "grip_fixed", "grip_moving", "clamped",
                            "gauge_mark_spheres", "nominal_thickness_mm"})
        EXPECT_TRUE(s.contains(key)) << key;
    EXPECT_EQ(s["shape"], "rectangle");
    EXPECT_EQ(s["layers"], 1);
    EXPECT_GT(s["particles"].get<int>(), 100);
    EXPECT_GT(s["bonds"].get<int>(), s["particles"].get<int>());
    EXPECT_GT(s["grip_fixed"].get<int>(), 0);
    EXPECT_EQ(s["grip_fixed"], s["grip_moving"]);
    EXPECT_EQ(s["clamped"], 0);
    EXPECT_GT(s["gauge_mark_spheres"].get<int>(), 0);
    EXPECT_NEAR(s["particles"].get<double>() / s["estimated_particles"].get<double>(), 1.0, 0.1);
}

TEST(CliSpecimen, SmallPunctureDisc) {
    ScratchDir scratch("specimen-puncture");
    const auto r = run_cli({"specimen", (kExamples / "puncture-small.json").string()}, scratch.path);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json s = json::parse(r.out);
    EXPECT_EQ(s["shape"], "astm-d4833-disc");
    EXPECT_GT(s["clamped"].get<int>(), 0);
    EXPECT_EQ(s["grip_fixed"], 0);
    EXPECT_LT(s["clamped"].get<int>(), s["particles"].get<int>());
}

TEST(CliSpecimen, PaperBlockMatchesThePapersCount) {
    ScratchDir scratch("specimen-paper");
    const auto r =
        run_cli({"specimen", (kExamples / "paper-block-tensile-1layer.json").string()}, scratch.path);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NEAR(json::parse(r.out)["particles"].get<double>() / 28564.0, 1.0, 0.02);
}

TEST(CliSpecimen, BadInputExits2) {
    ScratchDir scratch("specimen-bad");
    json j = read_json(kExamples / "tensile-small.json");
    j["specimen"]["sphere_diameter_mm"] = 0;
    const auto file = scratch.write_json("job.json", j);
    const auto r = run_cli({"specimen", file.string()}, scratch.path);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, file.string() + ": /specimen/sphere_diameter_mm: must be > 0\n");
}

}  // namespace
