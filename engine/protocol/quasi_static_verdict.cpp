#include "engine/protocol/quasi_static_verdict.hpp"

#include <cstdio>

namespace gmdem::protocol {

namespace {
std::string format(const char* fmt, double a, double b) {
    char buf[240];
    std::snprintf(buf, sizeof buf, fmt, a, b);
    return buf;
}
}  // namespace

QuasiStaticVerdict judge_quasi_static(const LoadingResult& r, const LoadingOptions& options,
                                      double sphere_diameter_m, double threshold) {
    QuasiStaticVerdict v;
    v.samples_to_peak = r.samples_to_peak;  // counted by quasi_static_check (loading.hpp)
    if (r.ke_to_elastic_max_pre_failure >= threshold)
        v.failures.push_back(
            format("kinetic / elastic energy reached %.3g before the first bond broke "
                   "(threshold %.3g): the loading's own inertia shows in the force",
                   r.ke_to_elastic_max_pre_failure, threshold));
    if (v.samples_to_peak < kMinSamplesToPeak)
        v.failures.push_back(
            format("only %.0f recorded points up to the peak above 20 %% of it (at least %.0f "
                   "are needed to judge the run): the run is too short or too coarse",
                   v.samples_to_peak, kMinSamplesToPeak));
    if (options.method == LoadingOptions::Method::Dynamic && sphere_diameter_m > 0 && r.critical_dt_s > 0) {
        v.speed_to_wave_speed = options.speed_m_s * r.critical_dt_s / sphere_diameter_m;
        if (v.speed_to_wave_speed >= kMaxSpeedToWaveSpeed)
            v.failures.push_back(
                format("the boundary moves at %.3g of the lattice's elastic wave speed (at most "
                       "%.3g for a quasi-static run): lower numerical_speed_mm_s",
                       v.speed_to_wave_speed, kMaxSpeedToWaveSpeed));
    }
    if (r.ke_to_elastic_at_peak > kMaxKineticToElasticAtPeak)
        v.failures.push_back(
            format("kinetic energy is %.3g times the elastic energy at the peak (at most %.3g): "
                   "the peak is an impact, not a resistance",
                   r.ke_to_elastic_at_peak, kMaxKineticToElasticAtPeak));
    v.passed = v.failures.empty();
    return v;
}

}  // namespace gmdem::protocol
