#pragma once
// The peak a test engineer reads: the highest boundary force at a recorded state in equilibrium (kinetic /
// elastic energy below the quasi-static threshold) before the first unstable breakage (bonds that start
// breaking and go on while kinetic energy reaches the threshold), so that the force read while a brittle
// crack runs, and the gauge strain read while it unloads the gauge section, are not taken for the
// specimen's resistance (docs/model.md, "Index metrics"). The dynamic maximum is kept beside it.
#include <cstdint>

#include "engine/protocol/loading.hpp"

namespace gmdem::protocol {

struct PeakReading {
    double force_N = 0;
    double travel_m = 0;
    double gauge_strain = 0;  // tensile: extensometer strain there
    std::uint64_t step = 0;
    bool quasi_static = false;  // false: no recorded state was in equilibrium, the dynamic maximum is used
};

// A recorded state in equilibrium: kinetic energy below threshold times the (positive) elastic energy.
bool in_equilibrium(const CurvePoint& c, double threshold);

// The dynamic maximum of the boundary force, tracked at every step.
PeakReading dynamic_peak(const LoadingResult& r);

// The largest force among the recorded points in equilibrium before the first unstable breakage; the
// dynamic maximum (quasi_static false) when there is none.
PeakReading quasi_static_peak(const LoadingResult& r, double threshold);

// Index of the first recorded point in equilibrium once the boundary has moved (r.curve.size() if none):
// the start-up transient of a dynamic run ends there.
std::size_t first_equilibrium_point(const LoadingResult& r, double threshold);

}  // namespace gmdem::protocol
