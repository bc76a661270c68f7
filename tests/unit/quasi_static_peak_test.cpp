// Index metrics read at the highest force in equilibrium (engine/protocol/quasi_static_peak.hpp), on the
// paper's 1-layer Type IV specimen, whose brittle crack (about 150 bonds within 0.02 mm of travel) spikes the
// force and unloads the gauge section while it runs: neither the sampling interval nor the numerical speed
// moves the metrics, and the gauge-mark strain at peak is that of the last intact state.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine/io/job_runner.hpp"

namespace {

const std::filesystem::path kSchemas = std::filesystem::path(GMDEM_SOURCE_DIR) / "schemas";

nlohmann::json read(const std::filesystem::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
}

// paper-tensile-1layer.json with the paper's Table 3 inline, recording every `record_every` steps.
nlohmann::json paper_tensile(double speed_factor, int record_every) {
    auto job = read(kSchemas / "examples" / "paper-tensile-1layer.json");
    job["parameters"] = {
        {"inline", read(kSchemas / "parameter-sets" / "meidani2017-hdpe.json")["parameters"]}};
    job["loading"]["numerical_speed_mm_s"] =
        job["loading"]["numerical_speed_mm_s"].get<double>() * speed_factor;
    job["numerics"]["record_every_steps"] = record_every;
    job["numerics"].erase("snapshot_strains");
    return job;
}

gmdem::io::RunOutcome run(const nlohmann::json& job) {
    gmdem::io::RunContext ctx;
    ctx.threads = 1;
    return gmdem::io::run_job(job, ctx);
}

const char* const kMetrics[] = {"peak_force_N", "elongation_at_yield", "elongation_at_yield_extensometer",
                                "secant_modulus_MPa", "initial_modulus_MPa"};

}  // namespace

TEST(QuasiStaticPeak, HalvingTheSamplingIntervalOrTheSpeedMovesNoMetricByHalfAPercent) {
    const auto base = run(paper_tensile(1.0, 10)).summary;
    const auto finer = run(paper_tensile(1.0, 5)).summary;
    const auto slower = run(paper_tensile(0.5, 20)).summary;  // the same sampling in travel
    EXPECT_EQ(base["peak_reading"], "quasi-static");
    for (const char* m : kMetrics) {
        const double b = base[m].get<double>();
        EXPECT_NEAR(finer[m].get<double>() / b, 1.0, 0.005) << m;
        EXPECT_NEAR(slower[m].get<double>() / b, 1.0, 0.005) << m;
    }
}

TEST(QuasiStaticPeak, TheGaugeStrainAtPeakIsThatOfTheLastIntactState) {
    const auto out = run(paper_tensile(1.0, 10));
    const auto& cols = out.curve["columns"];
    const auto col = [&](const char* name) {
        return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin());
    };
    const std::size_t broken = col("broken_bonds"), ext = col("strain_extensometer"), force = col("force_N");
    nlohmann::json last_intact;
    for (const auto& row : out.curve["rows"])
        if (row[broken].get<double>() == 0) last_intact = row;
    ASSERT_FALSE(last_intact.is_null());
    const auto& s = out.summary;
    EXPECT_NEAR(s["elongation_at_yield_extensometer"].get<double>() / last_intact[ext].get<double>(), 1.0,
                0.005);
    EXPECT_NEAR(s["peak_force_N"].get<double>() / last_intact[force].get<double>(), 1.0, 0.005);
    // The dynamic maximum, read while the crack runs, is kept beside it and is not the same state.
    EXPECT_GT(s["dynamic_peak"]["step"].get<double>(), last_intact[col("step")].get<double>());
}
