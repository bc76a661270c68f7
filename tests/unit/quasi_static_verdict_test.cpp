// The quasi-static check (engine/protocol/quasi_static_verdict.hpp) fails runs whose peak is not a
// quasi-static resistance, names why, and passes the documented small strip.
#include <gtest/gtest.h>

#include <string>

#include "engine/protocol/quasi_static_verdict.hpp"
#include "run_job_fixtures.hpp"

using gmdem::testing::run_summary;
using gmdem::testing::small_tensile_job;
namespace protocol = gmdem::protocol;

namespace {

bool any_failure_mentions(const nlohmann::json& qs, const std::string& words) {
    for (const auto& f : qs["failures"])
        if (f.get<std::string>().find(words) != std::string::npos) return true;
    return false;
}

// A curve of n points rising linearly to a peak at the last one, with the given kinetic / elastic ratio.
protocol::LoadingResult rising_curve(int n, double ke_to_elastic) {
    protocol::LoadingResult r;
    for (int i = 1; i <= n; ++i) {
        protocol::CurvePoint c;
        c.step = static_cast<std::uint64_t>(i * 100);
        c.force_N = 10.0 * i;
        c.elastic_J = 1e-3 * i * i;
        c.kinetic_J = ke_to_elastic * c.elastic_J;
        r.curve.push_back(c);
    }
    r.peak_force_N = 10.0 * n;
    r.step_at_peak = static_cast<std::uint64_t>(n * 100);
    protocol::quasi_static_check(r);
    r.critical_dt_s = 1e-7;
    return r;
}

}  // namespace

TEST(QuasiStaticVerdict, TheDocumentedSmallStripPasses) {
    const auto s = run_summary(small_tensile_job());
    EXPECT_TRUE(s["quasi_static"]["passed"].get<bool>()) << s["quasi_static"].dump();
    EXPECT_TRUE(s["quasi_static"]["failures"].empty());
}

TEST(QuasiStaticVerdict, AGripFasterThanTheElasticWaveFailsNamingSpeedAndSampling) {
    // 1,000 m/s without damping at the stability limit: the grip outruns the lattice, the run ends in a few
    // steps, and the force it reads is a fraction of the strip's strength.
    auto job = small_tensile_job();
    job["loading"]["numerical_speed_mm_s"] = 1e6;
    job["numerics"] = {{"timestep_safety", 1.0}, {"local_damping", 0.0}};
    const auto s = run_summary(job);
    const auto& qs = s["quasi_static"];
    EXPECT_FALSE(qs["passed"].get<bool>()) << qs.dump();
    EXPECT_TRUE(any_failure_mentions(qs, "elastic wave speed")) << qs.dump();
    EXPECT_GT(qs["speed_to_wave_speed"].get<double>(), protocol::kMaxSpeedToWaveSpeed);
    EXPECT_LT(qs["samples_to_peak"].get<int>(), protocol::kMinSamplesToPeak) << qs.dump();
    EXPECT_TRUE(any_failure_mentions(qs, "recorded points")) << qs.dump();
}

TEST(QuasiStaticVerdict, APeakWithMoreKineticThanElasticEnergyIsAnImpact) {
    protocol::LoadingOptions o;
    o.speed_m_s = 0.5;
    auto r = rising_curve(50, 1e-4);
    EXPECT_TRUE(protocol::judge_quasi_static(r, o, 0.3e-3, 0.01).passed);
    // Bonds break from the first contact (so nothing is judged before failure) and the peak is kinetic.
    for (auto& c : r.curve) c.broken_bonds = 5;
    r.curve.back().kinetic_J = 7.5 * r.curve.back().elastic_J;
    r.ke_to_elastic_max_pre_failure = 0;
    protocol::quasi_static_check(r);
    const auto v = protocol::judge_quasi_static(r, o, 0.3e-3, 0.01);
    EXPECT_FALSE(v.passed);
    ASSERT_EQ(v.failures.size(), 1u);
    EXPECT_NE(v.failures[0].find("impact"), std::string::npos) << v.failures[0];
}

TEST(QuasiStaticVerdict, TooFewRecordedPointsProveNothing) {
    protocol::LoadingOptions o;
    o.method = protocol::LoadingOptions::Method::Fire;
    const auto v = protocol::judge_quasi_static(rising_curve(4, 1e-4), o, 0.3e-3, 0.01);
    EXPECT_FALSE(v.passed);
    EXPECT_EQ(v.samples_to_peak, 4);
    EXPECT_EQ(v.speed_to_wave_speed, 0.0);  // not judged for FIRE
}
