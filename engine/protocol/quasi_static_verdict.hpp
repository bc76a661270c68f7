#pragma once
// Whether a run's peak is a quasi-static resistance, judged from its recorded curve (docs/model.md,
// "Quasi-static check"). Four criteria, each of which a run can fail on its own:
//   1. before the first bond breaks, kinetic / elastic energy stays below `threshold` (above 20 % of the
//   peak);
//   2. the curve holds at least kMinSamplesToPeak recorded points up to the peak above 20 % of it, so
//      criterion 1 judged something (a run of a few steps has no such points and proves nothing);
//   3. dynamic loading: the boundary moves at under kMaxSpeedToWaveSpeed of the lattice's elastic wave speed,
//      c ~ d / dt_crit (a 1-D chain: c = d sqrt(k/m), dt_crit = sqrt(m/k));
//   4. at the peak, kinetic energy does not exceed the stored elastic energy (else the peak is an impact).
#include <string>
#include <vector>

#include "engine/protocol/loading.hpp"

namespace gmdem::protocol {

inline constexpr int kMinSamplesToPeak = 10;
inline constexpr double kMaxSpeedToWaveSpeed = 0.01;
inline constexpr double kMaxKineticToElasticAtPeak = 1.0;

struct QuasiStaticVerdict {
    bool passed = false;
    std::vector<std::string> failures;  // one sentence per failed criterion
    int samples_to_peak = 0;            // criterion 2's count (LoadingResult::samples_to_peak)
    double speed_to_wave_speed = 0;     // criterion 3's ratio v dt_crit / d (0 for FIRE)
};

QuasiStaticVerdict judge_quasi_static(const LoadingResult& r, const LoadingOptions& options,
                                      double sphere_diameter_m, double threshold);

}  // namespace gmdem::protocol
