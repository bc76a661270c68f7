#pragma once
// A bonded-sphere system advanced by explicit leapfrog (YADE NewtonIntegrator semantics), compiled for one
// bond law (no virtual call per bond) and for rotations on or off.
//
// One step, from positions x_n and velocities v_{n-1/2}:
//   1. bond kernel: each bond's force from the law (parallel over bonds);
//   2. gather: each particle sums its bonds' forces in a fixed order, so the result is bit-identical for any
//      thread count;
//   3. unbonded contacts (unbonded_contacts.hpp) and the probe (probe_contact.hpp), in a fixed order;
//   4. integration with Cundall local damping (leapfrog_integrator.hpp); kinematic groups move at their
//      prescribed velocity, and their reactions are summed by fixed windows (group_reaction_sums.hpp).
// Two implementations of steps 1-4 (bond_kernel.hpp), bit-identical to each other: the reference kernel
// (reference_kernel.hpp) and the slot kernels (slot_kernel.hpp: scalar or AVX-512, on a thread schedule,
// slot_schedule.hpp). This class owns the system and what both kernels share.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include <omp.h>

#include "engine/core/bond_kernel.hpp"
#include "engine/core/bond_status.hpp"
#include "engine/core/group_reaction_sums.hpp"
#include "engine/core/leapfrog_integrator.hpp"
#include "engine/core/material.hpp"
#include "engine/core/particles.hpp"
#include "engine/core/probe_contact.hpp"
#include "engine/core/reference_kernel.hpp"
#include "engine/core/slot_kernel.hpp"
#include "engine/core/unbonded_contacts.hpp"

namespace gmdem {

template <class Law, bool Rotations>
class BondedModel {
  public:
    using Constants = typename Law::Constants;
    using State = typename Law::State;

    // The spheres: sized and filled before init.
    Particles& particles() { return p_; }
    const Particles& particles() const { return p_; }

    // bond_a[k] < bond_b[k] are bond k's spheres; groups: the kinematic groups 1..groups. kernel: Auto
    // resolves as bond_kernel.hpp says; Simd falls back to Scalar where it does not apply.
    void init(const Material& m, std::vector<std::uint32_t> bond_a, std::vector<std::uint32_t> bond_b,
              int groups, BondKernel kernel = BondKernel::Auto) {
        bond_a_ = std::move(bond_a);
        bond_b_ = std::move(bond_b);
        const std::size_t n = p_.size(), nb = bond_a_.size();
        kernel = resolve_bond_kernel(kernel);
        if (kernel != BondKernel::Reference && !slots_.build_layout(n, bond_a_, bond_b_))
            kernel = BondKernel::Reference;  // a bond list not sorted by (a, b), a < b
        if (kernel == BondKernel::Simd && !simd_kernels_supported()) kernel = BondKernel::Scalar;
        kernel_ = kernel;
        avoid_ratcheting_ = m.avoid_granular_ratcheting;
        std::vector<Constants> per_bond(nb);
        bool uniform = true;
        for (std::size_t k = 0; k < nb; ++k) {
            per_bond[k] = Law::constants(m, p_.radius[bond_a_[k]], p_.radius[bond_b_[k]],
                                         p_.position(bond_b_[k]) - p_.position(bond_a_[k]));
            uniform = uniform && per_bond[k] == per_bond[0];
        }
        build_bonds_of_sphere();
        group_velocity_.assign(static_cast<std::size_t>(groups) + 1, Vec3{});
        group_force_.assign(static_cast<std::size_t>(groups) + 1, Vec3{});
        for (std::size_t i = 0; i < n; ++i)
            if (p_.group[i] > groups)
                throw std::invalid_argument("sphere in a kinematic group above the last");
        reactions_.init(p_.group, static_cast<std::size_t>(groups));
        // Equal spheres of one material share their constants: one copy (stride 0) saves bandwidth.
        if (kernel_ == BondKernel::Reference)
            reference_.init(std::move(per_bond), uniform);
        else
            slots_.init(*this, per_bond, uniform, kernel_ == BondKernel::Simd);
        contacts_.init(p_, bonds_of_sphere_offset_, bonds_of_sphere_, bond_a_, bond_b_,
                       Law::constants(m, 1, 1, Vec3{}).kn, m);  // no direction: the isotropic mean
    }

    Integration& integration() { return integ_; }
    const Integration& integration() const { return integ_; }
    ProbeState& probe() { return probe_.state(); }
    const ProbeState& probe() const { return probe_.state(); }
    void set_group_velocity(std::size_t g, const Vec3& v) { group_velocity_.at(g) = v; }
    // The force the bonds exert on kinematic group g at the last step [N].
    Vec3 group_force(std::size_t g) const { return group_force_.at(g); }
    const std::vector<std::uint32_t>& bond_a() const { return bond_a_; }
    const std::vector<std::uint32_t>& bond_b() const { return bond_b_; }
    double time_s() const { return time_s_; }
    std::uint64_t step_count() const { return step_count_; }
    std::uint64_t broken_bonds() const { return broken_bonds_; }
    double external_work_J() const { return external_work_J_; }  // by the boundaries (grips, clamp, probe)
    double max_utilization() const { return max_utilization_; }  // largest load / strength of an intact bond

    BondKernel kernel() const { return kernel_; }
    // What runs: "reference", "scalar", "simd" (AVX-512 bonds and sums) or "simd-sum" (scalar law, AVX-512
    // sums).
    const char* kernel_description() const {
        return kernel_ == BondKernel::Simd ? slots_.description() : bond_kernel_name(kernel_);
    }
    // The slot kernels' work shares per thread: fixed (normalised; tests, timing) or, when empty, adaptive
    // (thread_balance.hpp). Numbers never depend on them.
    void set_thread_shares(const std::vector<double>& shares) { slots_.set_thread_shares(shares); }
    const ThreadBalance& thread_balance() const { return slots_.thread_balance(); }

    void step() {
        if (kernel_ == BondKernel::Reference)
            reference_.step(*this);
        else
            slots_.step(*this);
    }

    // body(begin, end) over contiguous parts of [0, n), one per thread of the step, on the threads the step
    // runs on: the slot kernels' team, or OpenMP's for the reference kernel.
    template <class F>
    void for_each_part(std::size_t n, const F& body) const {
        const std::size_t T = static_cast<std::size_t>(step_threads());
        auto part = [&](std::size_t t) { body(n * t / T, n * (t + 1) / T); };
        if (kernel_ == BondKernel::Reference) {
#pragma omp parallel for schedule(static) num_threads(T)
            for (std::size_t t = 0; t < T; ++t) part(t);
        } else {
            slots_.run_on(T, part);
        }
    }

    // Constants and state of bond k (in the bond list's order).
    const Constants& constants(std::size_t k) const {
        return kernel_ == BondKernel::Reference ? reference_.constants(k) : slots_.constants(k);
    }
    State bond_state(std::size_t k) const {
        return kernel_ == BondKernel::Reference ? reference_.state(k) : slots_.state(k);
    }

    // Critical time step of the explicit scheme, bounded with Gershgorin's theorem on the stiffness matrix:
    // lambda_max <= max_i 2 sum_j k_ij / m_i, dt_crit = 2 / sqrt(lambda_max). Includes the probe penalty.
    double critical_timestep() const {
        bool any_free = false;
        for (std::size_t i = 0; i < p_.size(); ++i) any_free = any_free || p_.group[i] == 0;
        double lam = 0;
        for (std::size_t i = 0; i < p_.size(); ++i) {
            if (any_free && p_.group[i] > 0) continue;  // kinematic spheres set no stability limit
            double k_trans = probe_.present() ? probe_.state().stiffness_N_m : 0.0, k_rot = 0;
            for (std::uint32_t e = bonds_of_sphere_offset_[i]; e < bonds_of_sphere_offset_[i + 1]; ++e) {
                const Constants& c = constants(bonds_of_sphere_[e] >> 1);
                k_trans += std::max(c.kn, c.ks);
                if constexpr (Rotations) {
                    const double r = p_.radius[i];
                    k_rot += c.ks * r * r + c.kr + c.ktw;
                }
            }
            lam = std::max(lam, 2.0 * k_trans * p_.inv_mass[i]);
            if constexpr (Rotations) lam = std::max(lam, 2.0 * k_rot * p_.inv_inertia[i]);
        }
        return lam > 0 ? 2.0 / std::sqrt(lam) : std::numeric_limits<double>::infinity();
    }

    // The smallest positive strength of any bond, min over bonds of (Cn A, Cs A) (eqs. 10-11) [N]: the
    // force scale of static equilibrium (protocol/fire_relaxation.hpp); infinity without bonds.
    double weakest_bond_strength_N() const {
        double w = std::numeric_limits<double>::infinity();
        for (std::size_t k = 0; k < bond_a_.size(); ++k) {
            const Constants& c = constants(k);
            if (c.fn_max > 0) w = std::min(w, c.fn_max);
            if (c.fs_max > 0) w = std::min(w, c.fs_max);
        }
        return w;
    }

    double kinetic_energy() const {
        double e = 0;
        for (std::size_t i = 0; i < p_.size(); ++i) {
            if (p_.group[i] > 0) continue;
            e += 0.5 * p_.mass[i] * (p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i]);
            if constexpr (Rotations)
                e += 0.5 / p_.inv_inertia[i] *
                     (p_.wx[i] * p_.wx[i] + p_.wy[i] * p_.wy[i] + p_.wz[i] * p_.wz[i]);
        }
        return e;
    }

    double elastic_energy() const {
        double e = 0;
        for (std::size_t k = 0; k < bond_a_.size(); ++k) {
            const std::uint32_t a = bond_a_[k], b = bond_b_[k];
            const Vec3 d{p_.x[b] - p_.x[a], p_.y[b] - p_.y[a], p_.z[b] - p_.z[a]};
            const double dist = norm(d);
            const double un = p_.radius[a] + p_.radius[b] - dist;
            const State s = bond_state(k);
            if (s.status != BondStatus::Bonded && un < 0) continue;
            e += Law::elastic_energy(constants(k), s, constants(k).kn * un, d * (1.0 / dist));
        }
        return e + contacts_.elastic_energy(p_) + probe_.energy_J();
    }

    // Normal force of bond k at the current positions (> 0 in compression) and its shear force magnitude.
    double bond_normal_force(std::size_t k) const {
        const std::uint32_t a = bond_a_[k], b = bond_b_[k];
        const State s = bond_state(k);
        if (s.status == BondStatus::Separated) return 0;
        const double dist = norm(Vec3{p_.x[b] - p_.x[a], p_.y[b] - p_.y[a], p_.z[b] - p_.z[a]});
        const double fn = constants(k).kn * (p_.radius[a] + p_.radius[b] - dist);
        return (s.status == BondStatus::Touching && fn < 0) ? 0 : fn;
    }
    double bond_shear_force(std::size_t k) const {
        return norm(bond_state(k).shear_force);
    }

    // Bytes of engine state: particle arrays, bond list, constants, states, force buffers, adjacency, layout,
    // unbonded contacts.
    std::size_t memory_bytes() const {
        auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
        std::size_t b = 0;
        for (const auto* v :
             {&p_.x,    &p_.y,        &p_.z,           &p_.vx, &p_.vy, &p_.vz, &p_.fx, &p_.fy,
              &p_.fz,   &p_.wx,       &p_.wy,          &p_.wz, &p_.tx, &p_.ty, &p_.tz, &p_.radius,
              &p_.mass, &p_.inv_mass, &p_.inv_inertia, &p_.x0, &p_.y0, &p_.z0})
            b += bytes(*v);
        b += bytes(p_.group) + bytes(bond_a_) + bytes(bond_b_) + bytes(bonds_of_sphere_offset_) +
             bytes(bonds_of_sphere_);
        b += reference_.memory_bytes() + slots_.memory_bytes();
        return b + contacts_.memory_bytes() + reactions_.memory_bytes();
    }

    // Memory traffic of one step if every array it touches went to memory once per access [bytes], counted as
    // STREAM counts its arrays (a read or a write of each element once): the persistent arrays (indices,
    // constants, radii, masses, states, positions, velocities, forces) and the buffers that carry each bond's
    // force to its spheres where they are as large as the bond list. The roofline figure of
    // bench/step_bench.cpp.
    std::size_t step_traffic_bytes() const {
        const std::size_t n = p_.size();
        const std::size_t rot = Rotations ? 2 : 1;  // + angular velocity and torque
        const std::size_t b = n * (2 * 6 * sizeof(double) * rot + 3 * sizeof(double) * rot +
                                   2 * sizeof(double) + 1);  // x, v r/w; f (t) w; radius, 1/m; group
        return b + (kernel_ == BondKernel::Reference ? reference_.step_traffic_bytes(*this)
                                                     : slots_.step_traffic_bytes());
    }

  private:
    friend class ReferenceKernel<Law, Rotations>;
    friend class SlotKernel<Law, Rotations>;

    Particles p_;
    std::vector<std::uint32_t> bond_a_, bond_b_;
    // Each sphere's bonds in ascending bond order, as (bond << 1) | side (CSR: offsets, entries).
    std::vector<std::uint32_t> bonds_of_sphere_offset_, bonds_of_sphere_;
    bool avoid_ratcheting_ = true;  // Material::avoid_granular_ratcheting
    Integration integ_;
    ProbeContact probe_;
    UnbondedContacts contacts_;
    GroupReactionSums reactions_;
    std::vector<Vec3> group_velocity_;  // prescribed velocity per kinematic group (index 0 unused)
    std::vector<Vec3> group_force_;     // force the bonds exert on each group at the last step [N]
    double time_s_ = 0;
    std::uint64_t step_count_ = 0, broken_bonds_ = 0;
    double external_work_J_ = 0;
    double max_speed_ = 0;        // max |v| of the last step [m/s]
    double max_utilization_ = 0;  // largest load / strength of any intact bond at the last step
    BondKernel kernel_ = BondKernel::Reference;
    ReferenceKernel<Law, Rotations> reference_;
    SlotKernel<Law, Rotations> slots_;

    void build_bonds_of_sphere() {
        const std::size_t n = p_.size(), nb = bond_a_.size();
        bonds_of_sphere_offset_.assign(n + 1, 0);
        for (std::size_t k = 0; k < nb; ++k) {
            ++bonds_of_sphere_offset_[bond_a_[k] + 1];
            ++bonds_of_sphere_offset_[bond_b_[k] + 1];
        }
        for (std::size_t i = 0; i < n; ++i) bonds_of_sphere_offset_[i + 1] += bonds_of_sphere_offset_[i];
        bonds_of_sphere_.assign(2 * nb, 0);
        std::vector<std::uint32_t> fill(bonds_of_sphere_offset_.begin(), bonds_of_sphere_offset_.end() - 1);
        for (std::size_t k = 0; k < nb; ++k) {
            bonds_of_sphere_[fill[bond_a_[k]]++] = static_cast<std::uint32_t>(k << 1);
            bonds_of_sphere_[fill[bond_b_[k]]++] = static_cast<std::uint32_t>((k << 1) | 1u);
        }
    }

    // Threads of the step: OpenMP's thread count for the caller (SimulationOptions::threads sets it), one
    // inside a parallel region.
    static int step_threads() {
        return omp_in_parallel() ? 1 : std::max(1, omp_get_max_threads());
    }

    // ---- the end of a step, shared by both kernels ----
    void sum_reaction_window(std::uint32_t w) {
        reactions_.sum_window(w, p_.fx.data(), p_.fy.data(), p_.fz.data());
    }

    // Reaction of each kinematic group (its windows summed this step), and the work of the boundaries.
    void group_reactions() {
        const double dt = integ_.dt;
        for (std::size_t g = 1; g < group_force_.size(); ++g) {
            const Vec3 s = reactions_.total(g);
            group_force_[g] = s;
            // The machine holds the group against the bonds: it applies -s and does work -s . v dt.
            external_work_J_ -= dot(s, group_velocity_[g]) * dt;
        }
        if (probe_.present()) external_work_J_ += -probe_.state().force_z * probe_.state().velocity_z * dt;
    }

    double integrate_one(std::size_t i) {
        return integrate_sphere<Rotations>(p_, integ_, group_velocity_, i);
    }

    void integrate_all() {
        const std::size_t n = p_.size();
        double vmax2 = 0;
#pragma omp parallel for schedule(static) reduction(max : vmax2) if (n > kParallelFromWork)
        for (std::size_t i = 0; i < n; ++i) vmax2 = std::max(vmax2, integrate_one(i));
        max_speed_ = std::sqrt(vmax2);
    }

    void finish_step() {
        const double dt = integ_.dt;
        if (probe_.present()) probe_.advance(p_, dt);
        time_s_ += dt;
        ++step_count_;
        contacts_.advance(max_speed_ * dt);
    }
};

}  // namespace gmdem
