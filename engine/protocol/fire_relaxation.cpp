#include "engine/protocol/fire_relaxation.hpp"

#include <algorithm>
#include <cmath>

#include "engine/protocol/loading.hpp"

namespace gmdem::protocol {
namespace {

// Sets free sphere i's velocity to (ux, uy, uz) keeping x - v dt (the velocity change acts before the
// position update of the step just taken: the semi-implicit order of FIRE 2.0).
inline void set_velocity(Particles& p, std::size_t i, double dt, double ux, double uy, double uz) {
    p.x[i] += (ux - p.vx[i]) * dt;
    p.y[i] += (uy - p.vy[i]) * dt;
    p.z[i] += (uz - p.vz[i]) * dt;
    p.vx[i] = ux;
    p.vy[i] = uy;
    p.vz[i] = uz;
}

bool has_rotations(const Particles& p) {
    return !p.wx.empty();
}

// The per-sphere loops run on the step's threads from this many spheres on (below, waking them costs more
// than the loop); every loop either touches each sphere alone or sums in fixed blocks (fire_sums), so the
// result is the same bits on any thread count.
constexpr std::size_t kParallelFromSpheres = 50'000;

// body(i) for every i < n, on the step's threads (Simulation::for_each_part) from kParallelFromSpheres on.
template <class F>
void for_each_sphere(const Simulation& sim, std::size_t n, const F& body) {
    auto part = [&](std::size_t i0, std::size_t i1) {
        for (std::size_t i = i0; i < i1; ++i) body(i);
    };
    if (n >= kParallelFromSpheres)
        sim.for_each_part(n, part);
    else
        part(0, n);
}

struct FireSums {
    double power = 0, f2 = 0, v2 = 0, t2 = 0, w2 = 0, f2_max = 0;
};

// F.v, |F|^2, |v|^2 (and their rotational terms) over the free spheres, and the largest |F_i|^2: partial sums
// over fixed blocks of spheres, added in block order whatever thread summed each.
FireSums fire_sums(const Simulation& sim, bool rot, std::vector<FireSums>& partial) {
    constexpr std::size_t kBlock = 4096;
    const Particles& p = sim.particles();
    const std::size_t n = p.size(), blocks = (n + kBlock - 1) / kBlock;
    partial.assign(blocks, FireSums{});
    auto block = [&](std::size_t b) {
        FireSums q;
        for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
            if (p.group[i] != kFree) continue;
            q.power += p.fx[i] * p.vx[i] + p.fy[i] * p.vy[i] + p.fz[i] * p.vz[i];
            const double fi2 = p.fx[i] * p.fx[i] + p.fy[i] * p.fy[i] + p.fz[i] * p.fz[i];
            q.f2 += fi2;
            q.f2_max = std::max(q.f2_max, fi2);
            q.v2 += p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
            if (rot) {
                q.power += p.tx[i] * p.wx[i] + p.ty[i] * p.wy[i] + p.tz[i] * p.wz[i];
                q.t2 += p.tx[i] * p.tx[i] + p.ty[i] * p.ty[i] + p.tz[i] * p.tz[i];
                q.w2 += p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i];
            }
        }
        partial[b] = q;
    };
    if (n >= kParallelFromSpheres)
        sim.for_each_part(blocks, [&](std::size_t b0, std::size_t b1) {
            for (std::size_t b = b0; b < b1; ++b) block(b);
        });
    else
        for (std::size_t b = 0; b < blocks; ++b) block(b);
    FireSums t;
    for (const FireSums& q : partial) {
        t.power += q.power;
        t.f2 += q.f2;
        t.v2 += q.v2;
        t.t2 += q.t2;
        t.w2 += q.w2;
        t.f2_max = std::max(t.f2_max, q.f2_max);
    }
    return t;
}

}  // namespace

double residual_force_N(const Simulation& sim) {
    std::vector<FireSums> partial;
    return std::sqrt(fire_sums(sim, false, partial).f2);  // as fire_relax measures it
}

void halt_free_spheres(Simulation& sim) {
    Particles& p = sim.particles_for_relaxation();
    const double dt = sim.dt();
    const bool rot = has_rotations(p);
    for_each_sphere(sim, p.size(), [&](std::size_t i) {
        if (p.group[i] != kFree) return;
        set_velocity(p, i, dt, 0, 0, 0);
        if (rot) p.wx[i] = p.wy[i] = p.wz[i] = 0;  // no orientation state: the kernel integrates w dt itself
    });
}

FireResult fire_relax(Simulation& sim, const FireOptions& o, const std::function<double()>& force_scale_N,
                      const std::atomic<bool>* cancel, const std::function<bool()>& failed,
                      const std::function<double()>& sphere_force_scale_N) {
    FireResult r;
    const double damping = sim.local_damping();
    sim.set_local_damping(0);  // FIRE is the damping: the steps are plain Newton (Bitzek et al. 2006, eq. 1)
    Particles& p = sim.particles_for_relaxation();
    const std::size_t n = p.size();
    const bool rot = has_rotations(p);
    const double dt_job = sim.dt(), dt_max = std::max(dt_job, o.dt_max_critical * sim.critical_timestep());
    double dt = dt_job;
    // A new step size from the next step on, keeping x - v dt (v scaled by old / new).
    auto change_dt = [&](double next) {
        const double s = dt / next;
        for_each_sphere(sim, n, [&](std::size_t i) {
            if (p.group[i] != kFree) return;
            p.vx[i] *= s;
            p.vy[i] *= s;
            p.vz[i] *= s;
            if (rot) {
                p.wx[i] *= s;
                p.wy[i] *= s;
                p.wz[i] *= s;
            }
        });
        dt = next;
        sim.set_dt(dt);
    };
    double alpha = o.alpha_start;
    std::uint32_t positive = 0;
    std::vector<FireSums> partial;
    // At least one step: the forces held before it may predate the last boundary move.
    while (r.iterations < o.max_iterations) {
        if (cancel && r.iterations % 64 == 63 && cancel->load(std::memory_order_relaxed)) break;
        if (failed && r.iterations % 64 == 63 && failed()) {
            r.failed = true;
            break;
        }
        sim.step();  // forces at x, then v += F/m dt, x += v dt
        ++r.iterations;
        const FireSums sum = fire_sums(sim, rot, partial);
        const double power = sum.power, f2 = sum.f2, v2 = sum.v2, t2 = sum.t2, w2 = sum.w2,
                     f2_max = sum.f2_max;
        r.residual_N = std::sqrt(f2);
        r.max_sphere_force_N = std::sqrt(f2_max);
        if (!std::isfinite(r.residual_N)) break;
        if (r.residual_N <= o.force_tolerance * force_scale_N() &&
            (!sphere_force_scale_N ||
             r.max_sphere_force_N <= o.sphere_force_tolerance * sphere_force_scale_N())) {
            r.converged = true;
            r.kinetic_J = sim.kinetic_energy();  // what the halt below removes
            break;
        }
        if (power > 0) {
            // v <- (1 - alpha) v + alpha |v| F / |F| (Bitzek et al. 2006, eq. 2, global norms).
            const double mix = f2 > 0 ? alpha * std::sqrt(v2 / f2) : 0;
            const double mix_w = t2 > 0 ? alpha * std::sqrt(w2 / t2) : 0;
            for_each_sphere(sim, n, [&](std::size_t i) {
                if (p.group[i] != kFree) return;
                set_velocity(p, i, dt, (1 - alpha) * p.vx[i] + mix * p.fx[i],
                             (1 - alpha) * p.vy[i] + mix * p.fy[i], (1 - alpha) * p.vz[i] + mix * p.fz[i]);
                if (rot) {
                    p.wx[i] = (1 - alpha) * p.wx[i] + mix_w * p.tx[i];
                    p.wy[i] = (1 - alpha) * p.wy[i] + mix_w * p.ty[i];
                    p.wz[i] = (1 - alpha) * p.wz[i] + mix_w * p.tz[i];
                }
            });
            if (++positive > o.n_min) {
                alpha *= o.f_alpha;
                if (dt < dt_max) change_dt(std::min(dt * o.f_inc, dt_max));
            }
        } else {
            halt_free_spheres(sim);  // uphill: stop where the forces were evaluated, restart the mixing
            alpha = o.alpha_start;
            positive = 0;
            if (dt > dt_job) change_dt(std::max(dt * o.f_dec, dt_job));
        }
    }
    if (!r.converged) r.kinetic_J = sim.kinetic_energy();
    halt_free_spheres(sim);
    if (dt != dt_job) change_dt(dt_job);  // the spheres are at rest: only the step changes
    sim.set_local_damping(damping);
    return r;
}

std::uint64_t displace_with_boundary(Simulation& sim, LoadingDriver& driver, const std::vector<double>& d,
                                     double boundary_m, double max_chunk_m) {
    Particles& p = sim.particles_for_relaxation();
    const std::size_t n = p.size();
    const double dt = sim.dt();
    double d_max = std::abs(boundary_m);
    const std::size_t nd = d.empty() ? 0 : n;
    for (std::size_t i = 0; i < nd; ++i)  // once per displacement, serially
        if (p.group[i] == kFree)
            d_max = std::max(d_max, std::sqrt(d[3 * i] * d[3 * i] + d[3 * i + 1] * d[3 * i + 1] +
                                              d[3 * i + 2] * d[3 * i + 2]));
    if (!(d_max > 0)) return 0;
    const auto chunks = static_cast<std::uint64_t>(std::ceil(d_max / max_chunk_m));
    const double share = 1.0 / static_cast<double>(chunks);
    for (std::uint64_t c = 0; c < chunks; ++c) {
        halt_free_spheres(sim);
        for_each_sphere(sim, nd, [&](std::size_t i) {
            if (p.group[i] != kFree) return;
            const double dx = d[3 * i] * share, dy = d[3 * i + 1] * share, dz = d[3 * i + 2] * share;
            p.x[i] += dx;  // moved with v = d / dt: x - v dt is kept
            p.y[i] += dy;
            p.z[i] += dz;
            p.vx[i] = dx / dt;
            p.vy[i] = dy / dt;
            p.vz[i] = dz / dt;
        });
        driver.set_speed(sim, boundary_m * share / dt);
        sim.step();
    }
    driver.set_speed(sim, 0);
    halt_free_spheres(sim);
    return chunks;
}

}  // namespace gmdem::protocol
