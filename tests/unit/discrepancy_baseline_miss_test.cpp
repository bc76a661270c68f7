// The discrepancy analysis does not fail when its baseline calibration misses its 1 % tolerance by a little
// (a noisy DEM objective can): it goes on from the calibration's best point and says so in the report. A
// best point far from the targets is no baseline, and the analysis still fails, naming the calibration.
#include <algorithm>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "tests/synthetic/discrepancy_fixture.hpp"
#include "tests/synthetic/synthetic_hdpe.hpp"

using nlohmann::json;
namespace analysis = gmdem::analysis;

namespace {

json one_condition_dataset() {
    return gmdem::testing::synthetic_dataset(gmdem::testing::SyntheticHdpe{}, {{50, 23, "MD", 3}});
}

analysis::DiscrepancyOutcome analyse(const json& dataset, const analysis::CurveRunner& run) {
    static const auto registry = std::make_shared<gmdem::io::SchemaRegistry>(
        gmdem::io::SchemaRegistry::load(std::filesystem::path(GMDEM_SOURCE_DIR) / "schemas"));
    const auto prepare = analysis::make_child_preparer(
        registry.get(),
        gmdem::io::directory_parameter_sets(registry->dir() / "parameter-sets", registry.get()));
    return analysis::run_discrepancy(gmdem::testing::discrepancy_job(dataset), prepare, run);
}

// The real runs, with the calibration's yield strengths changed by `change` (the runs of the analysis after
// the baseline are left as they are).
analysis::CurveRunner calibration_changed(std::function<double(double, const json&)> change) {
    analysis::InProcessRunnerOptions o;
    o.threads = 1;
    return [real = analysis::in_process_curve_runner(o), change](const json& job, const std::string& label) {
        auto out = real(job, label);
        if (label.find(": baseline") != std::string::npos)
            out.summary["yield_strength_kN_per_m"] =
                change(out.summary["yield_strength_kN_per_m"].get<double>(), job);
        return out;
    };
}

}  // namespace

TEST(DiscrepancyBaseline, ACalibrationThatMissesItsToleranceByALittleKeepsItsBestPointAndGoesOn) {
    // Every calibration run reads at least 2 % off the target (a reading nearer is pushed out to 2 %), so no
    // run lands within 1 % of it; the target is what an unchanged analysis calibrates to.
    const double target =
        analyse(one_condition_dataset(), calibration_changed([](double y, const json&) { return y; }))
            .result["baseline"]["source"]["final"]["yield_strength_kN_per_m"]["target"]
            .get<double>();
    const auto noisy = calibration_changed([target](double y, const json&) {
        return y < target ? std::min(y, 0.98 * target) : std::max(y, 1.02 * target);
    });
    analysis::DiscrepancyOutcome d;
    ASSERT_NO_THROW(d = analyse(one_condition_dataset(), noisy));
    const json& source = d.result["baseline"]["source"];
    ASSERT_TRUE(source.contains("missed")) << source.dump(1);
    EXPECT_FALSE(source["missed"].get<std::string>().empty());
    for (const auto& [name, err] : source["best_errors"].items())
        if (err.value("fitted", false)) {
            EXPECT_LE(std::abs(err["relative_error"].get<double>()), 0.10) << name;
        }
    EXPECT_TRUE(d.result.contains("findings"));
    EXPECT_FALSE(d.table["rows"].empty());
}

TEST(DiscrepancyBaseline, ABestPointFarFromTheTargetsStillFailsNamingTheCalibration) {
    const auto stuck = calibration_changed([](double, const json&) { return 1e4; });  // no parameter moves it
    try {
        analyse(one_condition_dataset(), stuck);
        FAIL() << "the analysis went on from a baseline thousands of times off its targets";
    } catch (const gmdem::io::JobError& e) {
        EXPECT_NE(std::string(e.what()).find("the baseline calibration failed"), std::string::npos)
            << e.what();
    }
}
