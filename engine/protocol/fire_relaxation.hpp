#pragma once
// Static relaxation of the free spheres with FIRE (Bitzek, Koskinen, Gahler, Moseler, Gumbsch 2006, PRL 97,
// 170201), in the semi-implicit Euler form of FIRE 2.0 (Guenole et al. 2020, Comput. Mater. Sci. 175,
// 109584): after each undamped step v <- (1 - alpha) v + alpha |v| F/|F| while the power F.v is positive;
// where it is not, the spheres stop; the step grows (f_inc) while the power stays positive, up to a fraction
// of the Gershgorin critical step, and shrinks (f_dec, not below the job's) when it does not. Every change
// keeps x - v dt, so the incremental shear history of the
// bonds sees each displacement exactly once (simulation.hpp, particles_for_relaxation).
#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "engine/core/simulation.hpp"

namespace gmdem::protocol {

struct FireOptions {
    double alpha_start = 0.25;  // FIRE 2.0 (Guenole et al. 2020, Table 1; Bitzek et al. 2006: 0.1)
    double f_alpha = 0.99;      // alpha <- f_alpha alpha after n_min steps of positive power
    std::uint32_t n_min = 5;
    double f_inc = 1.1, f_dec = 0.5;  // dt <- f_inc dt after n_min steps of positive power, f_dec dt uphill
    double dt_max_critical = 0.8;     // dt stays within [the job's dt, this fraction of the critical step]
    double force_tolerance = 1e-4;    // converged: |F| of the free spheres (2-norm) <= this * force scale
    double force_floor_N = 1.0;       // the force scale is at least this (a boundary that carries ~nothing)
    // and, with a sphere force scale, every free sphere's |F| <= this * that scale
    double sphere_force_tolerance = 1e-3;
    std::uint64_t max_iterations = 20'000;
};

struct FireResult {
    std::uint64_t iterations = 0;  // steps taken (each one force evaluation)
    bool converged = false;
    double residual_N = 0;          // |F| (2-norm over the free spheres' translational forces) at the end
    double max_sphere_force_N = 0;  // the largest |F| on any free sphere at the end
    double kinetic_J = 0;           // kinetic energy left at the end, before the spheres are halted
    bool failed = false;            // ended by failed(): the specimen gave way during the relaxation
};

// Relaxes until |F| <= force_tolerance * force_scale_N() and, given sphere_force_scale_N, no free sphere's
// unbalanced force exceeds sphere_force_tolerance * sphere_force_scale_N() (a bound on every sphere whatever
// the specimen's size, where the 2-norm over all of them grows with it), taking at least one step; the
// scales are read again every step (e.g. the boundary force, which changes while bonds break). Local damping
// is switched off meanwhile and restored. Ends with the spheres at rest at the positions of the last force
// evaluation, whose forces the protocol then reads.
// A set cancel flag, or failed() returning true (both read every 64 steps), ends it early, unconverged.
FireResult fire_relax(Simulation& sim, const FireOptions& o, const std::function<double()>& force_scale_N,
                      const std::atomic<bool>* cancel = nullptr, const std::function<bool()>& failed = {},
                      const std::function<double()>& sphere_force_scale_N = {});

// |F| of the free spheres at the last force evaluation.
double residual_force_N(const Simulation& sim);

// Stops every free sphere where the last force evaluation saw it (x -= v dt, v = 0; angular velocity 0).
void halt_free_spheres(Simulation& sim);

// Moves free sphere i by d[i] (3 per sphere) in chunks of at most max_chunk_m per step while the boundary
// moves boundary_m along with it (set_speed = chunk / dt for those steps); ends halted with the boundary at
// rest. Returns the steps taken. Each chunk is one force evaluation, so bonds see (and may break under) every
// intermediate state, and no sphere jumps further than the contact skin allows between neighbour checks.
struct LoadingDriver;
std::uint64_t displace_with_boundary(Simulation& sim, LoadingDriver& driver, const std::vector<double>& d,
                                     double boundary_m, double max_chunk_m);

}  // namespace gmdem::protocol
