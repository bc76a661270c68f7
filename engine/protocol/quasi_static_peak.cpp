#include "engine/protocol/quasi_static_peak.hpp"

#include <algorithm>

namespace gmdem::protocol {

bool in_equilibrium(const CurvePoint& c, double threshold) {
    return c.elastic_J > 0 && c.kinetic_J < threshold * c.elastic_J;
}

namespace {

// Index of the first recorded point of the first unstable breakage: bonds start breaking there and, before
// the breakage stops (two recorded points without a new broken bond), kinetic energy reaches the threshold
// (a crack running on the energy it releases). curve.size() when breakage never runs away.
std::size_t crack_onset(const std::vector<CurvePoint>& curve, double threshold) {
    for (std::size_t i = 1; i < curve.size(); ++i) {
        if (curve[i].broken_bonds <= curve[i - 1].broken_bonds) continue;
        std::size_t quiet = 0;
        for (std::size_t k = i; k < curve.size() && quiet < 2; ++k) {
            if (!in_equilibrium(curve[k], threshold) && curve[k].elastic_J > 0) return i;
            quiet = curve[k].broken_bonds > curve[k - 1].broken_bonds ? 0 : quiet + 1;
        }
    }
    return curve.size();
}

}  // namespace

std::size_t first_equilibrium_point(const LoadingResult& r, double threshold) {
    for (std::size_t i = 0; i < r.curve.size(); ++i)
        if (r.curve[i].travel_m > 0 && in_equilibrium(r.curve[i], threshold)) return i;
    return r.curve.size();
}

PeakReading dynamic_peak(const LoadingResult& r) {
    return {r.peak_force_N, r.travel_at_peak_m, r.gauge_strain_at_peak, r.step_at_peak, false};
}

PeakReading quasi_static_peak(const LoadingResult& r, double threshold) {
    const std::size_t onset = crack_onset(r.curve, threshold);
    const CurvePoint* best = nullptr;
    for (std::size_t i = 0; i < onset; ++i) {
        const CurvePoint& c = r.curve[i];
        if (in_equilibrium(c, threshold) && (!best || c.force_N > best->force_N)) best = &c;
    }
    if (!best) return dynamic_peak(r);
    return {best->force_N, best->travel_m, best->gauge_strain, best->step, true};
}

}  // namespace gmdem::protocol
