#include "engine/protocol/loading.hpp"

#include "engine/protocol/incremental_loading.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace gmdem::protocol {
namespace {

double smoothstep(double s) {
    s = std::clamp(s, 0.0, 1.0);
    return s * s * (3 - 2 * s);
}

std::string instability_message(const Simulation& sim, const std::string& what) {
    std::ostringstream m;
    m << what << " at step " << sim.steps() << " (t = " << sim.time()
      << " s): the explicit scheme is unstable; "
      << "likely cause: the time step (" << sim.dt() << " s, critical estimate " << sim.critical_timestep()
      << " s) is too large for the stiffness, e.g. timestep_safety above 1, an extreme modulus or probe "
         "stiffness";
    return m.str();
}

}  // namespace

Snapshot take_snapshot(const Simulation& sim, const std::string& label, double travel_m) {
    Snapshot s;
    const Particles& p = sim.particles();
    s.label = label;
    s.time_s = sim.time();
    s.travel_m = travel_m;
    s.x = p.x;
    s.y = p.y;
    s.z = p.z;
    s.radius = p.radius;
    s.group = p.group;
    const std::size_t n = p.size();
    s.ux.resize(n);
    s.uy.resize(n);
    s.uz.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        s.ux[i] = p.x[i] - p.x0[i];
        s.uy[i] = p.y[i] - p.y0[i];
        s.uz[i] = p.z[i] - p.z0[i];
    }
    s.bonds = sim.bond_forces();
    return s;
}

CurvePoint sample_point(const Simulation& sim, const LoadingDriver& driver) {
    CurvePoint c;
    c.time_s = sim.time();
    c.travel_m = driver.travel(sim);
    c.force_N = driver.force(sim);
    c.reaction_N = driver.reaction(sim);
    c.gauge_strain = driver.gauge_strain(sim);
    c.step = sim.steps();
    c.broken_bonds = sim.broken_bonds();
    c.kinetic_J = sim.kinetic_energy();
    c.elastic_J = sim.elastic_energy();
    c.work_J = sim.external_work();
    if (!std::isfinite(c.kinetic_J) || !std::isfinite(c.elastic_J))
        throw InstabilityError(instability_message(sim, "non-finite energy"));
    // Energy balance: damping and breakage only remove energy, so what is stored cannot exceed the work
    // put in; a kinetic excess means the integration is creating energy.
    if (c.kinetic_J > c.elastic_J && c.kinetic_J + c.elastic_J > 1.5 * std::abs(c.work_J) + 1e-9)
        throw InstabilityError(instability_message(sim, "kinetic energy above the work done"));
    return c;
}

void quasi_static_check(LoadingResult& r) {
    r.samples_to_peak = 0;
    for (const CurvePoint& c : r.curve) {
        if (c.step > r.step_at_peak) break;
        if (c.force_N < 0.2 * r.peak_force_N || c.elastic_J <= 0) continue;
        ++r.samples_to_peak;
        r.ke_to_elastic_max_pre_peak = std::max(r.ke_to_elastic_max_pre_peak, c.kinetic_J / c.elastic_J);
        if (c.broken_bonds == 0)
            r.ke_to_elastic_max_pre_failure =
                std::max(r.ke_to_elastic_max_pre_failure, c.kinetic_J / c.elastic_J);
    }
    const CurvePoint* near_peak = nullptr;
    for (const CurvePoint& c : r.curve)
        if (c.step <= r.step_at_peak) near_peak = &c;
    if (near_peak && near_peak->elastic_J > 0)
        r.ke_to_elastic_at_peak = near_peak->kinetic_J / near_peak->elastic_J;
}

void take_due_snapshots(const Simulation& sim, const std::vector<double>& snapshot_travels_m,
                        std::size_t& next, double travel_m, const LoadingHooks& hooks) {
    while (next < snapshot_travels_m.size() && travel_m >= snapshot_travels_m[next]) {
        if (hooks.snapshot) {
            std::ostringstream label;
            label << "travel_mm=" << snapshot_travels_m[next] * 1e3;
            hooks.snapshot(take_snapshot(sim, label.str(), travel_m));
        }
        ++next;
    }
}

LoadingResult run_loading(Simulation& sim, LoadingDriver& driver, const LoadingOptions& o,
                          const LoadingHooks& hooks) {
    if (o.method == LoadingOptions::Method::Fire) return run_incremental_loading(sim, driver, o, hooks);
    if (!(o.speed_m_s > 0)) throw std::invalid_argument("loading speed must be > 0");
    if (!(o.max_travel_m > 0)) throw std::invalid_argument("travel limit must be > 0");
    LoadingResult r;
    r.dt_s = sim.dt();
    r.critical_dt_s = sim.critical_timestep();
    const double dt = sim.dt();
    const double ramp_time = o.ramp_fraction * o.max_travel_m / o.speed_m_s;
    const double expected_steps = o.max_travel_m / (o.speed_m_s * dt);
    const std::uint64_t record_every =
        o.record_every > 0 ? o.record_every
                           : std::max<std::uint64_t>(1, static_cast<std::uint64_t>(expected_steps / 4000));
    std::vector<double> snaps = o.snapshot_travels_m;
    std::sort(snaps.begin(), snaps.end());
    std::size_t next_snap = 0;

    driver.start(sim);
    auto last_progress = std::chrono::steady_clock::now();
    const double start_time = sim.time();
    bool past_peak_drop = false;
    double reported_fraction = 0;

    auto record = [&]() { r.curve.push_back(sample_point(sim, driver)); };

    record();
    const double fast = o.adaptive ? o.fast_factor * o.speed_m_s : o.speed_m_s;
    bool slow = !o.adaptive;
    const double damping = sim.local_damping();
    if (!slow && o.fast_local_damping >= 0) sim.set_local_damping(o.fast_local_damping);
    double speed_factor = 1.0;        // current speed / fast speed, eased towards its target
    const double ease = 1.0 / 200.0;  // reach a new speed in a few hundred steps, without a shock
    while (true) {
        if (!slow && (sim.max_bond_utilization() >= o.slow_utilization || sim.broken_bonds() > 0)) {
            slow = true;
            r.travel_at_slowdown_m = driver.travel(sim);
            sim.set_local_damping(damping);
        }
        const double target = slow ? o.speed_m_s / fast : 1.0;
        speed_factor += (target - speed_factor) * ease;
        const double t = sim.time() - start_time;
        const double v =
            fast * speed_factor * (ramp_time > 0 ? smoothstep(t * fast / o.speed_m_s / ramp_time) : 1.0);
        driver.set_speed(sim, std::max(v, 1e-3 * o.speed_m_s));
        sim.step();
        const std::uint64_t steps = sim.steps();
        const double travel = driver.travel(sim);
        const double force = driver.force(sim);
        if (force > r.peak_force_N) {
            r.peak_force_N = force;
            r.travel_at_peak_m = travel;
            r.gauge_strain_at_peak = driver.gauge_strain(sim);
            r.step_at_peak = steps;
        }
        if (steps % 100 == 0 && !sim.finite())
            throw InstabilityError(instability_message(sim, "non-finite positions"));
        if (steps % record_every == 0) record();
        take_due_snapshots(sim, snaps, next_snap, travel, hooks);
        if (hooks.cancel && steps % 64 == 0 && hooks.cancel->load(std::memory_order_relaxed)) {
            r.cancelled = true;
            r.stop_reason = "cancelled";
            break;
        }
        // The drop rule needs broken bonds: before any bond fails a force dip is a loading transient, not
        // failure.
        past_peak_drop = r.peak_force_N > 0 && sim.broken_bonds() > 0 && steps > r.step_at_peak &&
                         force < o.stop_force_fraction * r.peak_force_N &&
                         travel > r.travel_at_peak_m + 0.01 * o.max_travel_m;  // not a contact-onset flicker
        if (past_peak_drop) {
            std::ostringstream m;
            m << "force dropped below " << o.stop_force_fraction << " of the peak";
            r.stop_reason = m.str();
            break;
        }
        if (travel >= o.max_travel_m) {
            r.stop_reason = "travel limit";
            break;
        }
        if (steps >= o.max_steps) {
            r.stop_reason = "step limit";
            break;
        }
        if (hooks.progress && steps % 64 == 0) {
            const auto now = std::chrono::steady_clock::now();
            if (std::chrono::duration<double>(now - last_progress).count() >= o.progress_interval_s) {
                last_progress = now;
                LoadingProgress pr;
                pr.step = steps;
                pr.travel_m = travel;
                pr.force_N = force;
                pr.peak_force_N = r.peak_force_N;
                double frac = travel / o.max_travel_m;
                if (sim.broken_bonds() > 0 && r.peak_force_N > 0 &&
                    force < r.peak_force_N)  // failing: the drop
                    frac = std::max(
                        frac, (r.peak_force_N - force) / (r.peak_force_N * (1 - o.stop_force_fraction)));
                reported_fraction =
                    std::max(reported_fraction, std::clamp(frac, 0.0, 0.999));  // never backwards
                pr.fraction = reported_fraction;
                hooks.progress(pr);
            }
        }
    }
    if (r.curve.empty() || r.curve.back().step != sim.steps()) record();
    r.steps = sim.steps();
    quasi_static_check(r);
    return r;
}

}  // namespace gmdem::protocol
