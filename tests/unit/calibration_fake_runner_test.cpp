// analysis::run_calibration against a fake ChildRunner with an analytic response: it recovers the
// parameters the targets came from, in few runs; a calibration that cannot converge fails with its best
// point and the reason; thickness scaling, the secant rule and the puncture prediction.
#include "engine/analysis/calibration.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "calibration_test_support.hpp"

namespace {

using gmdem::analysis::CalibrationFailed;
using gmdem::analysis::run_calibration;
using gmdem::testing::AnalyticSheet;
using nlohmann::json;

json small_base() {
    std::ifstream in(gmdem::testing::kSchemaDir / "examples" / "tensile-small.json");
    return json::parse(in);
}
json small_puncture() {
    std::ifstream in(gmdem::testing::kSchemaDir / "examples" / "puncture-small.json");
    return json::parse(in);
}

// Targets an analytic sheet gives at (E, C), on the sheet's own thickness (no scaling).
json targets_at(const AnalyticSheet& sheet, double E, double C, bool with_modulus) {
    const json s = sheet.summary(E, C);
    json t = {{"yield_strength_kN_per_m", s["yield_strength_kN_per_m"]},
              {"elongation_at_yield", s["elongation_at_yield"]},
              {"thickness_mm", sheet.thickness_mm}};
    if (with_modulus) t["modulus_MPa"] = s["initial_modulus_MPa"];
    return t;
}

TEST(CalibrationFake, RecoversTheAnalyticAnswerWithModulus) {
    AnalyticSheet sheet;
    json spec = {{"kind", "calibration"},
                 {"base", small_base()},
                 {"targets", targets_at(sheet, 2e9, 0.7e9, true)},
                 {"initial", {{"particle_modulus_Pa", 3e9}, {"cohesion_Pa", 1e9}}},
                 {"tolerances", {{"modulus_relative", 1e-3}, {"yield_strength_relative", 1e-3}}}};
    const json r = run_calibration(spec, gmdem::testing::offline_preparer(), sheet.runner());
    ASSERT_EQ(r["status"], "converged");
    EXPECT_NEAR(r["parameters"]["particle_modulus_Pa"].get<double>() / 2e9, 1.0, 5e-3);
    EXPECT_NEAR(r["parameters"]["normal_cohesion_Pa"].get<double>() / 0.7e9, 1.0, 5e-3);
    EXPECT_EQ(r["parameters"]["shear_cohesion_Pa"], r["parameters"]["normal_cohesion_Pa"]);
    EXPECT_EQ(r["parameters"]["stiffness_ratio"], 0.3);
    EXPECT_LE(sheet.runs, 10);
    EXPECT_EQ(r["provenance"]["children"].size(), static_cast<std::size_t>(sheet.runs));
    EXPECT_LE(r["provenance"]["iterations"]["particle_modulus_Pa"].get<int>(), 5);
    EXPECT_LE(r["provenance"]["iterations"]["cohesion_Pa"].get<int>(), 5);
    EXPECT_LE(std::abs(r["final"]["modulus_MPa"]["relative_error"].get<double>()), 1e-3);
    EXPECT_LE(std::abs(r["final"]["yield_strength_kN_per_m"]["relative_error"].get<double>()), 1e-3);
    EXPECT_FALSE(r["final"]["elongation_at_yield"]["fitted"].get<bool>());
    EXPECT_TRUE(r["puncture"].is_null());
    // Every child is a complete, resolved job.
    for (const auto& c : r["provenance"]["children"]) {
        EXPECT_TRUE(c["job"]["parameters"].contains("inline"));
        EXPECT_TRUE(c["job"]["parameters"]["inline"].contains("adhesion_area"));
        EXPECT_TRUE(c.contains("summary"));
        EXPECT_FALSE(c["label"].get<std::string>().empty());
    }
    // The output parameter set validates.
    EXPECT_TRUE(gmdem::testing::schema_registry().validate("parameter-set", r["parameter_set"]).empty());
    EXPECT_NEAR(r["reference"]["paper_table3"]["particle_modulus_Pa"].get<double>(), 3e9, 1);
}

TEST(CalibrationFake, NoModulusCalibratesToTheSecantAndSaysSo) {
    AnalyticSheet sheet;
    json spec = {{"kind", "calibration"},
                 {"base", small_base()},
                 {"targets", targets_at(sheet, 2e9, 0.7e9, false)},
                 {"tolerances", {{"modulus_relative", 1e-3}, {"yield_strength_relative", 1e-3}}}};
    const json r = run_calibration(spec, gmdem::testing::offline_preparer(), sheet.runner());
    ASSERT_EQ(r["status"], "converged");
    EXPECT_TRUE(r["specimen_targets"]["modulus_from_secant"].get<bool>());
    EXPECT_EQ(r["specimen_targets"]["modulus_metric"], "secant");
    EXPECT_NE(r["specimen_targets"]["note"].get<std::string>().find(
                  "secant that joins the origin to the yield point"),
              std::string::npos);
    EXPECT_NEAR(r["parameters"]["particle_modulus_Pa"].get<double>() / 2e9, 1.0, 5e-3);
    EXPECT_NEAR(r["parameters"]["normal_cohesion_Pa"].get<double>() / 0.7e9, 1.0, 5e-3);
    // Linear-brittle: matching the secant and the yield strength matches the elongation too.
    EXPECT_LE(std::abs(r["final"]["elongation_at_yield"]["relative_error"].get<double>()), 3e-3);
}

TEST(CalibrationFake, ThicknessScalingAndPuncturePrediction) {
    AnalyticSheet sheet;  // a 0.3 mm specimen standing for a 1.5 mm sheet
    const json s = sheet.summary(2e9, 0.7e9);
    json targets = {{"yield_strength_kN_per_m", 5 * s["yield_strength_kN_per_m"].get<double>()},
                    {"elongation_at_yield", s["elongation_at_yield"]},
                    {"puncture_resistance_N", 5 * 30 * 0.7 * 1.1},  // the fake predicts 10 % below
                    {"thickness_mm", 1.5}};
    json spec = {{"kind", "calibration"},
                 {"base", small_base()},
                 {"puncture", small_puncture()},
                 {"targets", targets}};
    const json r = run_calibration(spec, gmdem::testing::offline_preparer(), sheet.runner());
    ASSERT_EQ(r["status"], "converged");
    EXPECT_NEAR(r["specimen_targets"]["thickness_factor"].get<double>(), 0.2, 1e-12);
    EXPECT_NEAR(r["parameters"]["normal_cohesion_Pa"].get<double>() / 0.7e9, 1.0, 0.02);
    ASSERT_TRUE(r["puncture"].is_object());
    EXPECT_EQ(r["puncture"]["status"], "succeeded");
    EXPECT_FALSE(r["puncture"]["fitted"].get<bool>());
    EXPECT_NEAR(r["puncture"]["target_N"].get<double>(), 30 * 0.7 * 1.1, 1e-9);
    EXPECT_NEAR(r["puncture"]["relative_error"].get<double>(), 1 / 1.1 - 1, 0.02);
    EXPECT_TRUE(r["provenance"]["final_errors"].contains("puncture_resistance_N"));
}

TEST(CalibrationFake, NonConvergenceFailsWithBestPointAndReason) {
    AnalyticSheet sheet;
    json spec = {{"kind", "calibration"},
                 {"base", small_base()},
                 {"targets", targets_at(sheet, 2e9, 0.7e9, true)},
                 {"initial", {{"particle_modulus_Pa", 30e9}, {"cohesion_Pa", 1e9}}},
                 {"tolerances", {{"modulus_relative", 1e-9}, {"yield_strength_relative", 1e-9}}},
                 {"max_iterations_per_parameter", 1}};
    try {
        run_calibration(spec, gmdem::testing::offline_preparer(), sheet.runner());
        FAIL() << "expected CalibrationFailed";
    } catch (const CalibrationFailed& e) {
        const std::string why = e.what();
        EXPECT_NE(why.find("E_i search"), std::string::npos) << why;
        EXPECT_NE(why.find("best"), std::string::npos) << why;
        EXPECT_EQ(e.result["status"], "failed");
        ASSERT_TRUE(e.result["best"].is_object());
        EXPECT_GT(e.result["best"]["particle_modulus_Pa"].get<double>(), 0);
        EXPECT_TRUE(e.result["best"]["errors"].contains("modulus_MPa"));
        EXPECT_EQ(e.result["provenance"]["children"].size(), 2u);
    }
}

TEST(CalibrationFake, FailedChildFailsTheCalibration) {
    AnalyticSheet sheet;
    auto inner = sheet.runner();
    gmdem::analysis::ChildRunner runner = [&](const json& job, const std::string& label) -> json {
        if (job["parameters"]["inline"]["particle_modulus_Pa"].get<double>() < 2.5e9)
            throw gmdem::io::JobError("unstable at step 12");
        return inner(job, label);
    };
    json spec = {
        {"kind", "calibration"}, {"base", small_base()}, {"targets", targets_at(sheet, 2e9, 0.7e9, true)}};
    try {
        run_calibration(spec, gmdem::testing::offline_preparer(), runner);
        FAIL() << "expected CalibrationFailed";
    } catch (const CalibrationFailed& e) {
        EXPECT_NE(std::string(e.what()).find("unstable at step 12"), std::string::npos) << e.what();
        EXPECT_EQ(e.result["provenance"]["children"].back()["status"], "failed");
    }
}

TEST(CalibrationFake, BadSpecFailsBeforeAnyRun) {
    AnalyticSheet sheet;
    json spec = {
        {"kind", "calibration"}, {"base", small_base()}, {"targets", {{"yield_strength_kN_per_m", 1}}}};
    EXPECT_THROW(run_calibration(spec, gmdem::testing::offline_preparer(), sheet.runner()),
                 CalibrationFailed);
    json punct = {{"kind", "calibration"},
                  {"base", small_base()},
                  {"targets",
                   {{"yield_strength_kN_per_m", 1},
                    {"elongation_at_yield", 0.1},
                    {"thickness_mm", 1},
                    {"puncture_resistance_N", 5}}}};
    EXPECT_THROW(run_calibration(punct, gmdem::testing::offline_preparer(), sheet.runner()),
                 CalibrationFailed);
    EXPECT_EQ(sheet.runs, 0);
}

}  // namespace
