#pragma once
// The displacement-controlled loading loop both index tests share: the boundary (grip or probe) is
// accelerated smoothly to the numerical loading speed, the response is recorded, and the run stops once
// the force has dropped past a fraction of its peak or the travel limit is reached.
//
// Quasi-static practice (DEM): the numerical speed is far above the lab speed; local damping removes the
// inertia; every result reports the kinetic-to-elastic energy ratio so the user can judge it.
#include <atomic>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/simulation.hpp"
#include "engine/protocol/fire_relaxation.hpp"

namespace gmdem::protocol {

struct LoadingOptions {
    double speed_m_s = 0.5;            // numerical loading speed of the boundary
    double ramp_fraction = 0.02;       // share of the travel limit spent accelerating (smoothstep)
    double stop_force_fraction = 0.5;  // stop once F < fraction * F_peak after the peak
    double max_travel_m = 0;           // travel limit
    std::uint64_t record_every = 0;    // 0: about 4000 points over the travel limit
    std::uint64_t max_steps = 20'000'000;
    std::vector<double> snapshot_travels_m;  // particle snapshots when the travel passes these values
    double progress_interval_s = 0.25;
    // Adaptive speed: move at fast_factor x speed while every intact bond is below slow_utilization of its
    // strength and none has broken, then slow to `speed` for the failure (the peak is measured at `speed`).
    bool adaptive = false;
    double fast_factor = 10;
    double slow_utilization = 0.8;
    double fast_local_damping = -1;  // local damping during the fast phase (< 0: keep the job's damping)
    // Method: "dynamic" (the boundary moves at speed_m_s, local damping removes the inertia) or "fire"
    // (incremental_loading.hpp: the boundary moves in displacement increments and FIRE relaxes each to
    // static equilibrium; speed_m_s and the adaptive options are then unused).
    enum class Method { Dynamic, Fire };
    Method method = Method::Dynamic;
    double increment_m = 5e-6;          // fire: the first increment and the one after new breakage
    double elastic_increment_m = 5e-4;  // fire: the largest increment
    double min_increment_m = 1e-8;      // fire: the smallest, approaching a bond failure
    FireOptions fire;
};

struct CurvePoint {
    double time_s = 0;
    double travel_m = 0;      // grip or probe displacement from the start
    double force_N = 0;       // force the machine applies (grip pull, probe push), > 0
    double reaction_N = 0;    // tensile: reaction at the fixed grip; puncture: 0
    double gauge_strain = 0;  // tensile: extensometer strain from the gauge-mark spheres
    std::uint64_t step = 0;
    std::uint64_t broken_bonds = 0;
    double kinetic_J = 0, elastic_J = 0, work_J = 0;
};

struct LoadingProgress {
    double fraction = 0;
    std::uint64_t step = 0;
    double travel_m = 0, force_N = 0, peak_force_N = 0;
};

struct Snapshot {
    std::string label;
    double time_s = 0, travel_m = 0;
    std::vector<double> x, y, z, ux, uy, uz, radius;
    std::vector<std::uint8_t> group;
    BondForces bonds;
};

struct LoadingHooks {
    std::function<void(const LoadingProgress&)> progress;
    const std::atomic<bool>* cancel = nullptr;
    std::function<void(const Snapshot&)> snapshot;
};

struct LoadingResult {
    std::vector<CurvePoint> curve;
    double peak_force_N = 0;
    double travel_at_peak_m = 0;
    double gauge_strain_at_peak = 0;
    std::uint64_t step_at_peak = 0;
    std::uint64_t steps = 0;
    std::string stop_reason;  // "force dropped below ...", "travel limit", "step limit"
    bool cancelled = false;
    // Quasi-static check: kinetic / elastic energy at the peak and the largest value on the way to it
    // (points above 20 % of the peak force).
    double ke_to_elastic_at_peak = 0;
    double ke_to_elastic_max_pre_peak = 0;
    double ke_to_elastic_max_pre_failure =
        0;                             // the same before the first bond broke: the loading's own inertia
    int samples_to_peak = 0;           // the recorded points those ratios were taken over
    double travel_at_slowdown_m = -1;  // adaptive: travel where the speed dropped (-1: never)
    // fire: increments taken, those that hit FIRE's iteration limit, and the largest |F| / force scale left
    // at a recorded point before the peak.
    std::uint64_t increments = 0, unconverged_increments = 0;
    std::uint64_t gave_way_increments = 0;  // relaxations ended because the specimen gave way (past the peak)
    double max_relative_residual_pre_peak = 0;
    double dt_s = 0, critical_dt_s = 0;
};

// A run that went numerically wrong (non-finite state, energy created from nothing).
struct InstabilityError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// How the loop moves the boundary and reads it; implemented by the tensile and puncture protocols.
struct LoadingDriver {
    virtual ~LoadingDriver() = default;
    virtual void start(Simulation& sim) = 0;
    virtual void set_speed(Simulation& sim, double speed_m_s) = 0;
    virtual double travel(const Simulation& sim) const = 0;
    virtual double force(const Simulation& sim) const = 0;
    virtual double reaction(const Simulation&) const { return 0; }
    virtual double gauge_strain(const Simulation&) const { return 0; }
};

// One curve point of the current state; throws InstabilityError on a non-finite or energy-creating state.
CurvePoint sample_point(const Simulation& sim, const LoadingDriver& driver);

// The quasi-static check of r.curve (ke_to_elastic_*), from the recorded points up to r.step_at_peak.
void quasi_static_check(LoadingResult& r);

LoadingResult run_loading(Simulation& sim, LoadingDriver& driver, const LoadingOptions& options,
                          const LoadingHooks& hooks);

Snapshot take_snapshot(const Simulation& sim, const std::string& label, double travel_m);

// Passes every snapshot travel (sorted) that `travel_m` has reached since `next` to hooks.snapshot; advances
// next.
void take_due_snapshots(const Simulation& sim, const std::vector<double>& snapshot_travels_m,
                        std::size_t& next, double travel_m, const LoadingHooks& hooks);

}  // namespace gmdem::protocol
