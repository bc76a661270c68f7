#include "engine/protocol/incremental_loading.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <sstream>

namespace gmdem::protocol {
namespace {

void free_positions(const Simulation& sim, std::vector<double>& out) {
    const Particles& p = sim.particles();
    out.resize(3 * p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        out[3 * i] = p.x[i];
        out[3 * i + 1] = p.y[i];
        out[3 * i + 2] = p.z[i];
    }
}

void check_options(const LoadingOptions& o) {
    if (!(o.max_travel_m > 0)) throw std::invalid_argument("travel limit must be > 0");
    if (!(o.increment_m > 0)) throw std::invalid_argument("fire: the increment must be > 0");
    if (!(o.min_increment_m > 0 && o.min_increment_m <= o.increment_m))
        throw std::invalid_argument("fire: the smallest increment must be in (0, increment]");
    if (!(o.elastic_increment_m >= o.increment_m))
        throw std::invalid_argument("fire: the elastic increment must be >= the increment");
    if (!(o.fire.force_tolerance > 0)) throw std::invalid_argument("fire: the force tolerance must be > 0");
    if (o.fire.max_iterations == 0) throw std::invalid_argument("fire: the iteration limit must be > 0");
}

// What the increment rule and the predictor remember of the last increments.
struct IncrementHistory {
    bool have = false;
    double last_increment = 0, u_prev = 0, rate = 0;
    std::uint64_t broken_prev = 0;
    std::vector<double> x_prev, x_cur;  // free positions after the last two increments
    bool no_new_breakage(const Simulation& sim) const { return have && sim.broken_bonds() == broken_prev; }
};

// The increment: increment_m after new breakage (and first); otherwise growing up to 4-fold per increment
// towards elastic_increment_m, but at most half the travel to the utilization the last increments
// extrapolate to 1 (the next bond failure), so equilibria approach each failure geometrically down to
// min_increment_m and the last one before it lies close to it. The rate is the last increment's, but not
// below half the one before it (after new breakage: afresh): near a peak the utilization's change per
// increment falls to the equilibria's tolerance, and a rate read from that noise (or a bond unloading) is no
// sign that failure is far. Utilization not rising: the increment is held, not grown. (On the full Type IV
// with the elastoplastic law at n = 3.18 the utilization fell 0.99938 -> 0.99874 over two increments that
// then grew 4-fold each; the specimen broke 0.015 strain past the last equilibrium, and the break strain
// jumped with 1e-3 changes of n.)
double next_increment(const Simulation& sim, const LoadingOptions& o, const LoadingResult& r,
                      IncrementHistory& h, double u, double travel0, double last_force) {
    double inc = o.increment_m;
    if (h.no_new_breakage(sim)) {
        inc = std::min(o.elastic_increment_m, 4 * h.last_increment);
        h.rate = std::max((u - h.u_prev) / h.last_increment, 0.5 * h.rate);  // utilization per metre
        if (h.rate > 0)
            inc = std::min(inc, 0.5 * (1 - u) / h.rate);
        else
            inc = std::min(inc, h.last_increment);
        inc = std::max(inc, o.min_increment_m);
    } else {
        h.rate = 0;
    }
    // Once the force has dropped below the stop fraction, the stop rule only asks that it stays there 1 % of
    // the travel limit past the peak: one increment to that travel.
    const double confirm = r.travel_at_peak_m + 0.01 * o.max_travel_m - travel0;
    if (sim.broken_bonds() > 0 && last_force < o.stop_force_fraction * r.peak_force_N && confirm > 0)
        inc = std::max(inc, confirm + o.min_increment_m);
    return std::min(inc, o.max_travel_m - travel0 + 1e-12);
}

// Secant predictor: the last increment's field, scaled; not across new breakage (a crack's opening rate is no
// guide to the next increment). Empty: no prediction.
void predict_displacements(const Simulation& sim, const IncrementHistory& h, double inc,
                           std::vector<double>& d) {
    d.clear();
    if (!h.no_new_breakage(sim)) return;
    d.resize(h.x_cur.size());
    const double s = inc / h.last_increment;
    for (std::size_t k = 0; k < d.size(); ++k) d[k] = (h.x_cur[k] - h.x_prev[k]) * s;
}

// A relaxation in which bonds break and the boundary force falls below the stop fraction of the peak is the
// specimen giving way at this boundary position: past the peak there is no equilibrium nearby, and relaxing
// on would follow the whole cascade with FIRE's mixing decayed to nothing. It ends there, unconverged, and
// the drop rule decides on that point; so does the increment that confirms the drop (1 % of the travel limit
// on), once the force is still below the fraction. So is one in which bonds broke, the force is below the
// peak, and no equilibrium is reached within kGaveWayChecks checks (64 steps apart): a fracture swinging
// between partial load paths, which would otherwise run to fire_max_iterations (docs/model.md, FIRE loading).
FireResult relax_increment(Simulation& sim, LoadingDriver& driver, const LoadingOptions& o,
                           const LoadingResult& r, double last_force, const std::function<double()>& scale,
                           const std::function<double()>& sphere_scale, const LoadingHooks& hooks) {
    constexpr int kGaveWayChecks = 64;
    const std::uint64_t broken_before = sim.broken_bonds();
    const bool below_before = sim.broken_bonds() > 0 && last_force < o.stop_force_fraction * r.peak_force_N;
    int checks = 0;
    auto gave_way = [&]() {
        const double force = std::abs(driver.force(sim));
        const bool broke = sim.broken_bonds() > broken_before;
        if (++checks >= kGaveWayChecks && broke && force < r.peak_force_N) return true;
        return (broke || below_before) && r.peak_force_N > 0 &&
               force < o.stop_force_fraction * r.peak_force_N;
    };
    return fire_relax(sim, o.fire, scale, hooks.cancel, gave_way, sphere_scale);
}

// The stop rules after an equilibrium point c; sets r.stop_reason and returns true when one holds.
bool stop_after(const Simulation& sim, const LoadingOptions& o, const LoadingHooks& hooks,
                const CurvePoint& c, std::uint64_t steps0, LoadingResult& r) {
    if (hooks.cancel && hooks.cancel->load(std::memory_order_relaxed)) {
        r.cancelled = true;
        r.stop_reason = "cancelled";
        return true;
    }
    // The drop rule of run_loading (loading.cpp), on equilibrium points.
    if (r.peak_force_N > 0 && sim.broken_bonds() > 0 && c.step > r.step_at_peak &&
        c.force_N < o.stop_force_fraction * r.peak_force_N &&
        c.travel_m > r.travel_at_peak_m + 0.01 * o.max_travel_m) {
        std::ostringstream m;
        m << "force dropped below " << o.stop_force_fraction << " of the peak";
        r.stop_reason = m.str();
        return true;
    }
    if (c.travel_m >= o.max_travel_m) {
        r.stop_reason = "travel limit";
        return true;
    }
    if (sim.steps() - steps0 >= o.max_steps) {
        r.stop_reason = "step limit";
        return true;
    }
    return false;
}

// Progress: the travel's fraction of the limit, or after the peak the force's way to the stop fraction.
void report_progress(const Simulation& sim, const LoadingOptions& o, const LoadingHooks& hooks,
                     const LoadingResult& r, const CurvePoint& c,
                     std::chrono::steady_clock::time_point& last_progress, double& reported_fraction) {
    if (!hooks.progress) return;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_progress).count() < o.progress_interval_s) return;
    last_progress = now;
    LoadingProgress pr;
    pr.step = sim.steps();
    pr.travel_m = c.travel_m;
    pr.force_N = c.force_N;
    pr.peak_force_N = r.peak_force_N;
    double frac = c.travel_m / o.max_travel_m;
    if (sim.broken_bonds() > 0 && r.peak_force_N > 0 && c.force_N < r.peak_force_N)
        frac = std::max(frac, (r.peak_force_N - c.force_N) / (r.peak_force_N * (1 - o.stop_force_fraction)));
    reported_fraction = std::max(reported_fraction, std::clamp(frac, 0.0, 0.999));
    pr.fraction = reported_fraction;
    hooks.progress(pr);
}

}  // namespace

LoadingResult run_incremental_loading(Simulation& sim, LoadingDriver& driver, const LoadingOptions& o,
                                      const LoadingHooks& hooks) {
    check_options(o);
    LoadingResult r;
    r.dt_s = sim.dt();
    r.critical_dt_s = sim.critical_timestep();
    std::vector<double> snaps = o.snapshot_travels_m;
    std::sort(snaps.begin(), snaps.end());
    std::size_t next_snap = 0;

    driver.start(sim);
    driver.set_speed(sim, 0);
    const Particles& p = sim.particles();
    double r_max = 0;
    for (double rad : p.radius) r_max = std::max(r_max, rad);
    // A quarter of the contact skin (0.3 r_max, unbonded_contacts.hpp) per force evaluation.
    const double chunk_m = 0.075 * r_max;
    const std::uint64_t steps0 = sim.steps();
    r.curve.push_back(sample_point(sim, driver));

    IncrementHistory h;
    std::vector<double> d;
    free_positions(sim, h.x_cur);
    h.broken_prev = sim.broken_bonds();
    double reported_fraction = 0;
    auto last_progress = std::chrono::steady_clock::now();
    // Force scale of the tolerance: the largest boundary force so far (the load level the residual is
    // compared with, also after failure).
    auto scale = [&]() {
        return std::max({std::abs(driver.force(sim)), r.peak_force_N, o.fire.force_floor_N});
    };
    // And every sphere's: the weakest bond's strength times the margin the most utilized bond has left, 1 - u
    // (at least kMinMargin), so no sphere's unbalanced force is more than a fixed fraction of what breaks a
    // bond whatever the specimen's size, and a finer one as a failure nears (the equilibria that place the
    // peak). With the 2-norm rule alone the 6-layer disc's peak came out 2.4 % low at the tolerance that
    // placed the 1-layer one's within 0.2 % (2 N of residual over 151,000 spheres; a bond breaks at 22.5 N).
    constexpr double kMinMargin = 0.05;
    const double weakest_N = sim.weakest_bond_strength_N();
    std::function<double()> sphere_scale;
    if (std::isfinite(weakest_N))
        sphere_scale = [&]() {
            return weakest_N * std::clamp(1.0 - sim.max_bond_utilization(), kMinMargin, 1.0);
        };
    double last_force = 0;
    while (true) {
        const double travel0 = driver.travel(sim);
        const double u = sim.max_bond_utilization();
        const double inc = next_increment(sim, o, r, h, u, travel0, last_force);
        predict_displacements(sim, h, inc, d);
        h.broken_prev = sim.broken_bonds();
        h.u_prev = u;
        displace_with_boundary(sim, driver, d, inc, chunk_m);
        const FireResult fr = relax_increment(sim, driver, o, r, last_force, scale, sphere_scale, hooks);
        if (!sim.finite() || !std::isfinite(fr.residual_N))
            throw InstabilityError("fire: non-finite state at step " + std::to_string(sim.steps()));
        ++r.increments;
        if (fr.failed)
            ++r.gave_way_increments;
        else if (!fr.converged)
            ++r.unconverged_increments;
        h.x_prev.swap(h.x_cur);
        free_positions(sim, h.x_cur);
        h.last_increment = inc;
        h.have = true;

        CurvePoint c = sample_point(sim, driver);
        c.kinetic_J = fr.kinetic_J;  // the relaxation's residue (the spheres are halted after it)
        r.curve.push_back(c);
        last_force = c.force_N;
        if (c.force_N > r.peak_force_N) {
            r.peak_force_N = c.force_N;
            r.travel_at_peak_m = c.travel_m;
            r.gauge_strain_at_peak = c.gauge_strain;
            r.step_at_peak = c.step;
        }
        if (c.step <= r.step_at_peak)
            r.max_relative_residual_pre_peak =
                std::max(r.max_relative_residual_pre_peak, fr.residual_N / scale());
        take_due_snapshots(sim, snaps, next_snap, c.travel_m, hooks);
        if (stop_after(sim, o, hooks, c, steps0, r)) break;
        report_progress(sim, o, hooks, r, c, last_progress, reported_fraction);
    }
    r.steps = sim.steps();
    quasi_static_check(r);
    return r;
}

}  // namespace gmdem::protocol
