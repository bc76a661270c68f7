#pragma once
// A bonded-sphere system advanced by explicit leapfrog (YADE NewtonIntegrator semantics), compiled for one
// bond law (no virtual call per bond) and for rotations on or off.
//
// One step, from positions x_n and velocities v_{n-1/2}:
//   1. bond kernel: each bond's force into a per-bond buffer (parallel over bonds);
//   2. gather: each particle sums its bonds' forces in a fixed order (parallel over particles), so the
//      result is bit-identical for any thread count;
//   3. unbonded contacts and the probe, serially in a fixed order;
//   4. integration with Cundall local damping: v_{n+1/2} = v_{n-1/2} + a dt, x_{n+1} = x_n + v_{n+1/2} dt;
//      kinematic groups move at their prescribed velocity.
//
// Two implementations of that step (bond_kernel.hpp), bit-identical to each other:
//   reference (step_reference): the bond list as given, per-bond force buffers, a CSR gather, a separate
//     integration sweep;
//   slots (step_slots): bonds in the slot layout (slot_layout.hpp), the bond sweep by chunks of 8
//     spheres (AVX-512 for the brittle and elastoplastic law families, bond_kernel_avx512.cpp, or the law's
//     scalar compute), then one sweep that sums each sphere's forces in the reference order and integrates
//     it at once. Spheres that unbonded contacts or the probe may touch this step ("deferred") get their
//     bond sum in that sweep and are integrated after contacts and probe have added to it, serially, as in
//     the reference.
// Both kernels sum the groups' reactions by fixed windows of sphere indices (group_reaction_sums.hpp); the
// slot kernels' threads sum the windows inside their ranges at the end of their pass, from their own cache.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <limits>
#include <memory>
#include <stdexcept>
#include <thread>
#include <type_traits>
#include <vector>

#include <omp.h>

#include "engine/core/aligned_vector.hpp"
#include "engine/core/bond_kernel.hpp"
#include "engine/core/bond_law_cohesive_brittle.hpp"
#include "engine/core/bond_law_elastoplastic.hpp"
#include "engine/core/bond_status.hpp"
#include "engine/core/contact_kinematics.hpp"
#include "engine/core/group_reaction_sums.hpp"
#include "engine/core/material.hpp"
#include "engine/core/particles.hpp"
#include "engine/core/probe.hpp"
#include "engine/core/slot_layout.hpp"
#include "engine/core/step_team.hpp"
#include "engine/core/thread_balance.hpp"
#include "engine/core/unbonded_contacts.hpp"

namespace gmdem {

struct Integration {
    double local_damping = 0.2;        // Cundall non-viscous damping coefficient (YADE default 0.2)
    double viscous_damping_per_s = 0;  // mass-proportional viscous damping: f -= c m v
    double dt = 0;                     // [s]
};

struct ProbeState {
    bool present = false;
    ProbeGeometry geometry;
    double face_z = 0;         // [m]
    double velocity_z = 0;     // [m/s]
    double stiffness_N_m = 0;  // penalty stiffness
    double tan_phi = 0;        // probe-sphere friction
    double force_z = 0;        // force the spheres exert on the probe along z at the last step [N]
    double ks_N_m = 0;         // tangential penalty stiffness (friction only)
};

// Per-slot bond states of the slot kernels: an array of the law's State (any law), or for the laws with an
// AVX-512 kernel (the paper's brittle law, the elastoplastic law) the shear force as a 3-vector array in the
// layout's [chunk][slot][x|y|z][lane] order, the status as bytes and the plastic elongation as doubles, which
// the kernels load 8 at a time.
template <class State>
struct SlotStates {
    KernelVector<State> s;
    void assign(std::size_t n) { s.assign(n, State{}); }
    State get(std::size_t i) const { return s[i]; }
    void set(std::size_t i, const State& v) { s[i] = v; }
    std::size_t memory_bytes() const { return s.capacity() * sizeof(State); }
};

// The shear history and status of a slot, as the AVX-512 kernels read them.
struct SlotShearStatus {
    KernelVector<double> shear;
    KernelVector<std::uint8_t> status;
    void assign(std::size_t n) {
        shear.assign(3 * n, 0);
        status.assign(n, static_cast<std::uint8_t>(BondStatus::Bonded));
    }
    template <class State>
    void get(std::size_t i, State& st) const {
        const std::size_t v = SlotLayout::vec3_of_slot(i);
        st.shear_force = {shear[v], shear[v + 8], shear[v + 16]};
        st.status = static_cast<BondStatus>(status[i]);
    }
    template <class State>
    void set(std::size_t i, const State& st) {
        const std::size_t v = SlotLayout::vec3_of_slot(i);
        shear[v] = st.shear_force.x;
        shear[v + 8] = st.shear_force.y;
        shear[v + 16] = st.shear_force.z;
        status[i] = static_cast<std::uint8_t>(st.status);
    }
    std::size_t memory_bytes() const { return shear.capacity() * sizeof(double) + status.capacity(); }
};

template <>
struct SlotStates<CohesiveBrittleLaw<false>::State> : SlotShearStatus {
    using State = CohesiveBrittleLaw<false>::State;
    State get(std::size_t i) const {
        State st;
        SlotShearStatus::get(i, st);
        return st;
    }
    void set(std::size_t i, const State& st) { SlotShearStatus::set(i, st); }
};

template <>
struct SlotStates<ElastoplasticLaw::State> : SlotShearStatus {
    using State = ElastoplasticLaw::State;
    KernelVector<double> plastic;  // plastic elongation u_p [m]
    void assign(std::size_t n) {
        SlotShearStatus::assign(n);
        plastic.assign(n, 0);
    }
    State get(std::size_t i) const {
        State st;
        SlotShearStatus::get(i, st);
        st.plastic_elongation_m = plastic[i];
        return st;
    }
    void set(std::size_t i, const State& st) {
        SlotShearStatus::set(i, st);
        plastic[i] = st.plastic_elongation_m;
    }
    std::size_t memory_bytes() const {
        return SlotShearStatus::memory_bytes() + plastic.capacity() * sizeof(double);
    }
};

// The AVX-512 kernel a law runs on (bond_kernel_avx512.cpp): the paper's brittle law and the elastoplastic
// law, each with the wrappers that only change its constants (rate dependence, anisotropy).
enum class SimdLaw { None, Brittle, Elastoplastic };
template <class Law>
inline constexpr SimdLaw simd_law_of =
    (std::is_same_v<Law, CohesiveBrittleLaw<false>> ||
     std::is_base_of_v<CohesiveBrittleLaw<false>,
                       Law>)&&std::is_same_v<typename Law::State, CohesiveBrittleLaw<false>::State>&& std::
            is_same_v<typename Law::Constants, CohesiveBrittleLaw<false>::Constants>
        ? SimdLaw::Brittle
    : (std::is_same_v<Law, ElastoplasticLaw> || std::is_base_of_v<ElastoplasticLaw, Law>)&&std::is_same_v<
          typename Law::State, ElastoplasticLaw::State>&& std::is_same_v<typename Law::Constants,
                                                                         ElastoplasticLaw::Constants>
        ? SimdLaw::Elastoplastic
        : SimdLaw::None;

template <class Law, bool Rotations>
class BondedModel {
  public:
    using Constants = typename Law::Constants;
    using State = typename Law::State;
    static constexpr bool kSimdCapable = !Rotations && simd_law_of<Law> != SimdLaw::None;

    Particles p;
    std::vector<std::uint32_t> bond_a, bond_b;
    Integration integ;
    ProbeState probe;
    std::vector<Vec3> group_velocity;  // prescribed velocity per kinematic group (index 0 unused)
    std::vector<Vec3> group_force;     // force the bonds exert on each group at the last step [N]
    double time_s = 0;
    std::uint64_t step_count = 0;
    std::uint64_t broken_bonds = 0;
    double external_work_J = 0;        // work done by the boundaries (grips, clamp, probe)
    double damping_dissipation_J = 0;  // not tracked per component; derived by energy balance when needed
    double max_speed = 0;              // max |v| of the last step [m/s]
    double max_utilization = 0;        // largest load / strength of any intact bond at the last step

    // kernel: Auto resolves as bond_kernel.hpp says; Simd falls back to Scalar where it does not apply.
    void init(const Material& m, int groups, BondKernel kernel = BondKernel::Auto) {
        const std::size_t n = p.size(), nb = bond_a.size();
        kernel = resolve_bond_kernel(kernel);
        if (kernel != BondKernel::Reference) {
            layout.build(n, bond_a, bond_b);
            if (!layout.usable) kernel = BondKernel::Reference;  // a bond list not sorted by (a, b), a < b
        }
        if (kernel == BondKernel::Simd && (Rotations || !simd_kernels_supported()))
            kernel = BondKernel::Scalar;
        kernel_ = kernel;
        ratchet_ = m.avoid_granular_ratcheting;
        simd_bonds_ = kernel_ == BondKernel::Simd && kSimdCapable;  // else the law's scalar compute
        simd_sum_ = kernel_ == BondKernel::Simd && !Rotations;
        std::vector<Constants> per_bond(nb);
        bool uniform = true;
        for (std::size_t k = 0; k < nb; ++k) {
            per_bond[k] = Law::constants(m, p.radius[bond_a[k]], p.radius[bond_b[k]],
                                         p.position(bond_b[k]) - p.position(bond_a[k]));
            uniform = uniform && per_bond[k] == per_bond[0];
        }
        // CSR: for each particle, its bonds in ascending bond order, with the side it is on.
        adj_offset.assign(n + 1, 0);
        for (std::size_t k = 0; k < nb; ++k) {
            ++adj_offset[bond_a[k] + 1];
            ++adj_offset[bond_b[k] + 1];
        }
        for (std::size_t i = 0; i < n; ++i) adj_offset[i + 1] += adj_offset[i];
        adj.assign(2 * nb, 0);
        std::vector<std::uint32_t> fill(adj_offset.begin(), adj_offset.end() - 1);
        for (std::size_t k = 0; k < nb; ++k) {
            adj[fill[bond_a[k]]++] = static_cast<std::uint32_t>(k << 1);
            adj[fill[bond_b[k]]++] = static_cast<std::uint32_t>((k << 1) | 1u);
        }
        // Equal spheres of one material share their constants: keep one copy (stride 0), saving bandwidth.
        c_stride = uniform ? 0 : 1;
        if (kernel_ == BondKernel::Reference) {
            bond_c = std::move(per_bond);
            if (uniform && nb > 0) bond_c.resize(1);
            bond_s.assign(nb, State{});
            fbx.assign(nb, 0);
            fby.assign(nb, 0);
            fbz.assign(nb, 0);
            if constexpr (Rotations) {
                tax.assign(nb, 0);
                tay.assign(nb, 0);
                taz.assign(nb, 0);
                tbx.assign(nb, 0);
                tby.assign(nb, 0);
                tbz.assign(nb, 0);
            }
        } else {
            const std::size_t ns = layout.slots();
            if (uniform) {
                bond_c.assign(nb > 0 ? 1 : 0, nb > 0 ? per_bond[0] : Constants{});
            } else {
                bond_c.assign(
                    ns, per_bond.empty() ? Constants{} : per_bond[0]);  // unused slots: any valid constants
                for (std::size_t k = 0; k < nb; ++k) bond_c[layout.slot_of_bond[k]] = per_bond[k];
            }
            slot_s.assign(ns);
            deferred_flag.assign(layout.n_pad, 0);
            probe_flag_.assign(layout.n_pad, 0);
            probe_ex_.assign(layout.n_pad, 0);
            probe_ey_.assign(layout.n_pad, 0);
            probe_ez_.assign(layout.n_pad, 0);
            uniform_radius_ =
                std::all_of(p.radius.begin(), p.radius.end(), [&](double r) { return r == p.radius[0]; });
            compute_order();
            group_pad.assign(layout.n_pad, 0);
            std::copy(p.group.begin(), p.group.end(), group_pad.begin());
        }
        group_velocity.assign(static_cast<std::size_t>(groups) + 1, Vec3{});
        group_force.assign(static_cast<std::size_t>(groups) + 1, Vec3{});
        for (std::size_t i = 0; i < n; ++i)
            if (p.group[i] > groups)
                throw std::invalid_argument("sphere in a kinematic group above the last");
        reactions_.init(p.group, static_cast<std::size_t>(groups));
        reaction_deferred_.assign(reactions_.windows(), 0);
        contacts.init(p, adj_offset, adj, bond_a, bond_b, Law::constants(m, 1, 1, Vec3{}).kn,
                      m);  // no direction: the isotropic mean
        contact_material = m;
    }

    BondKernel kernel() const { return kernel_; }
    // The slot kernels' work shares per thread: fixed (normalised; tests, timing) or, when empty, adaptive
    // (thread_balance.hpp). Numbers never depend on them.
    void set_thread_shares(const std::vector<double>& shares) {
        fixed_shares_ = shares;
        balance_.reset(0);
        schedule_.threads = 0;  // rebuilt at the next step
    }
    const ThreadBalance& thread_balance() const { return balance_; }
    // What runs: "reference", "scalar", "simd" (AVX-512 bonds and sums) or "simd-sum" (scalar law, AVX-512
    // sums).
    const char* kernel_description() const {
        if (kernel_ != BondKernel::Simd) return bond_kernel_name(kernel_);
        return simd_bonds_ ? "simd" : "simd-sum";
    }

    // Critical time step of the explicit scheme, bounded with Gershgorin's theorem on the stiffness matrix:
    // lambda_max <= max_i 2 sum_j k_ij / m_i, dt_crit = 2 / sqrt(lambda_max). Includes the probe penalty.
    double critical_timestep() const {
        bool any_free = false;
        for (std::size_t i = 0; i < p.size(); ++i) any_free = any_free || p.group[i] == 0;
        double lam = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            if (any_free && p.group[i] > 0) continue;  // kinematic spheres set no stability limit
            double k_trans = probe.present ? probe.stiffness_N_m : 0.0, k_rot = 0;
            for (std::uint32_t e = adj_offset[i]; e < adj_offset[i + 1]; ++e) {
                const Constants& c = constants(adj[e] >> 1);
                k_trans += std::max(c.kn, c.ks);
                if constexpr (Rotations) {
                    const double r = p.radius[i];
                    k_rot += c.ks * r * r + c.kr + c.ktw;
                }
            }
            lam = std::max(lam, 2.0 * k_trans * p.inv_mass[i]);
            if constexpr (Rotations) lam = std::max(lam, 2.0 * k_rot * p.inv_inertia[i]);
        }
        return lam > 0 ? 2.0 / std::sqrt(lam) : std::numeric_limits<double>::infinity();
    }

    // Bytes of engine state: particle arrays, bond list, constants, states, force buffers, adjacency, layout,
    // unbonded contacts.
    std::size_t memory_bytes() const {
        auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
        std::size_t b = 0;
        for (const auto* v : {&p.x,    &p.y,        &p.z,           &p.vx, &p.vy, &p.vz, &p.fx, &p.fy,
                              &p.fz,   &p.wx,       &p.wy,          &p.wz, &p.tx, &p.ty, &p.tz, &p.radius,
                              &p.mass, &p.inv_mass, &p.inv_inertia, &p.x0, &p.y0, &p.z0})
            b += bytes(*v);
        b += bytes(p.group) + bytes(bond_a) + bytes(bond_b) + bytes(bond_c) + bytes(bond_s) +
             slot_s.memory_bytes();
        for (const auto* v : {&fbx, &fby, &fbz, &tax, &tay, &taz, &tbx, &tby, &tbz}) b += bytes(*v);
        for (const auto* v : {&schedule_.f_back, &schedule_.t_back, &schedule_.cross_f, &schedule_.cross_t})
            b += bytes(*v);
        b += bytes(schedule_.back_entry) + bytes(schedule_.sum_back);
        for (const auto& in : schedule_.cross_in) b += bytes(in.chunks) + bytes(in.lanes) + bytes(in.entry);
        for (const auto& v : schedule_.own_f) b += bytes(v);
        for (const auto& v : schedule_.own_t) b += bytes(v);
        b += bytes(schedule_.cross) + bytes(order_) + bytes(schedule_.sum_order) + bytes(schedule_.sum_entry);
        b += bytes(deferred_flag) + bytes(group_pad) + bytes(deferred_list) + layout.memory_bytes();
        return b + bytes(adj_offset) + bytes(adj) + contacts.memory_bytes() + reactions_.memory_bytes();
    }

    // Memory traffic of one step if every array it touches went to memory once per access [bytes], counted as
    // STREAM counts its arrays (a read or a write of each element once): the persistent arrays (indices,
    // constants, radii, masses, states, positions, velocities, forces) and the buffers that carry each bond's
    // force to its spheres where they are as large as the bond list (reference: per bond, written once, read
    // by both spheres). The slot kernels' force buffers are rings of recent chunks that stay in cache and are
    // not counted. The roofline figure of bench/step_bench.cpp.
    std::size_t step_traffic_bytes() const {
        const std::size_t n = p.size();
        auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
        const std::size_t rot = Rotations ? 2 : 1;  // + angular velocity and torque
        std::size_t b = n * (2 * 6 * sizeof(double) * rot + 3 * sizeof(double) * rot + 2 * sizeof(double) +
                             1);  // x, v r/w; f (t) w; radius, 1/m; group
        b += bytes(bond_c);
        if (kernel_ == BondKernel::Reference) {
            b += bytes(bond_a) + bytes(bond_b) + bytes(adj) + bytes(adj_offset) + 2 * bytes(bond_s);
            for (const auto* v : {&fbx, &fby, &fbz}) b += 3 * bytes(*v);  // written, read by a and b
            for (const auto* v : {&tax, &tay, &taz, &tbx, &tby, &tbz})
                b += 2 * bytes(*v);  // written, read by one
        } else {
            b += layout.memory_bytes() - bytes(layout.slot_of_bond) + 2 * slot_s.memory_bytes() +
                 bytes(deferred_flag);
            b += bytes(schedule_.back_entry);
        }
        return b;
    }

    // The smallest positive strength of any bond, min over bonds of (Cn A, Cs A) (eqs. 10-11) [N]: the
    // force scale of static equilibrium (protocol/fire_relaxation.hpp); infinity without bonds.
    double weakest_bond_strength_N() const {
        double w = std::numeric_limits<double>::infinity();
        for (std::size_t k = 0; k < bond_a.size(); ++k) {
            const Constants& c = constants(k);
            if (c.fn_max > 0) w = std::min(w, c.fn_max);
            if (c.fs_max > 0) w = std::min(w, c.fs_max);
        }
        return w;
    }

    // Constants and state of bond k (in the bond list's order).
    const Constants& constants(std::size_t k) const {
        if (kernel_ == BondKernel::Reference || c_stride == 0) return bond_c[k * c_stride];
        return bond_c[layout.slot_of_bond[k]];
    }
    State bond_state(std::size_t k) const {
        return kernel_ == BondKernel::Reference ? bond_s[k] : slot_s.get(layout.slot_of_bond[k]);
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
            run_on(T, part);
        }
    }

    void step() {
        if (kernel_ == BondKernel::Reference)
            step_reference();
        else
            step_slots();
    }

    double kinetic_energy() const {
        double e = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            if (p.group[i] > 0) continue;
            e += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
            if constexpr (Rotations)
                e += 0.5 / p.inv_inertia[i] * (p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i]);
        }
        return e;
    }

    double elastic_energy() const {
        double e = 0;
        for (std::size_t k = 0; k < bond_a.size(); ++k) {
            const std::uint32_t a = bond_a[k], b = bond_b[k];
            const double dist = norm(Vec3{p.x[b] - p.x[a], p.y[b] - p.y[a], p.z[b] - p.z[a]});
            const double un = p.radius[a] + p.radius[b] - dist;
            const State s = bond_state(k);
            if (s.status != BondStatus::Bonded && un < 0) continue;
            e += Law::elastic_energy(constants(k), s, constants(k).kn * un);
        }
        return e + contacts.elastic_energy(p) + probe_energy_J;
    }

    // Normal force of bond k at the current positions (> 0 in compression) and its shear force magnitude.
    double bond_normal_force(std::size_t k) const {
        const std::uint32_t a = bond_a[k], b = bond_b[k];
        const State s = bond_state(k);
        if (s.status == BondStatus::Separated) return 0;
        const double dist = norm(Vec3{p.x[b] - p.x[a], p.y[b] - p.y[a], p.z[b] - p.z[a]});
        const double fn = constants(k).kn * (p.radius[a] + p.radius[b] - dist);
        return (s.status == BondStatus::Touching && fn < 0) ? 0 : fn;
    }
    double bond_shear_force(std::size_t k) const {
        return norm(bond_state(k).shear_force);
    }

  private:
    BondKernel kernel_ = BondKernel::Reference;
    bool simd_bonds_ = false, simd_sum_ = false, uniform_radius_ = false;
    bool ratchet_ = true;  // Material::avoid_granular_ratcheting
    std::size_t c_stride = 1;
    std::vector<Constants> bond_c;  // reference: per bond (or one); slots: per flat slot (or one)
    std::vector<State> bond_s;      // reference kernel's states, per bond
    SlotStates<State> slot_s;       // slot kernels' states, per flat slot
    SlotLayout layout;
    std::vector<double> fbx, fby, fbz, tax, tay, taz, tbx, tby, tbz;  // reference kernel: per bond
    std::vector<std::uint32_t> adj_offset, adj;
    GroupReactionSums reactions_;
    std::vector<std::uint8_t> reaction_deferred_;        // slot kernels, per window: holds a deferred sphere
    std::vector<std::uint8_t> deferred_flag, group_pad;  // slot kernels, n_pad long
    std::vector<std::uint32_t> deferred_list;
    // Slot kernels: the probe's force on each candidate this step, and per sphere for those added in the
    // pass.
    std::vector<Vec3> probe_f_;
    std::vector<double> probe_e_;
    std::vector<std::uint8_t> probe_touch_;
    KernelVector<double> probe_ex_, probe_ey_, probe_ez_;
    KernelVector<std::uint8_t> probe_flag_;
    std::vector<std::uint32_t> probe_flagged_;
    std::size_t deferred_contacts_rebuilds = static_cast<std::size_t>(-1),
                deferred_probe_builds = static_cast<std::size_t>(-1);
    UnbondedContacts contacts;
    Material contact_material;
    double probe_energy_J = 0;
    std::vector<std::uint32_t> probe_candidates;
    std::size_t probe_builds = 0;
    double probe_skin_used = 1e300;
    double probe_face_at_build = 0;

    static constexpr std::size_t kBlockChunks = 32;  // blocks of the slot kernels' pass: 256 spheres
    static constexpr std::size_t kParallelFrom = kParallelFromWork;

    // ---- reference kernel ----
    void step_reference() {
        const double dt = integ.dt;
        const std::size_t nb = bond_a.size(), n = p.size();
        std::uint64_t broke_now = 0;
        double util = 0;
#pragma omp parallel if (nb + n > kParallelFrom)
        {
#pragma omp for schedule(static) reduction(+ : broke_now) reduction(max : util)
            for (std::size_t k = 0; k < nb; ++k) {
                const std::uint32_t a = bond_a[k], b = bond_b[k];
                PairKinematics kin;
                kin.d = {p.x[b] - p.x[a], p.y[b] - p.y[a], p.z[b] - p.z[a]};
                kin.dv = {p.vx[b] - p.vx[a], p.vy[b] - p.vy[a], p.vz[b] - p.vz[a]};
                kin.ra = p.radius[a];
                kin.rb = p.radius[b];
                kin.avoid_granular_ratcheting = ratchet_;
                if constexpr (Rotations) {
                    kin.wa = p.angular_velocity(a);
                    kin.wb = p.angular_velocity(b);
                }
                const auto out = Law::template compute<Rotations>(bond_c[k * c_stride], bond_s[k], kin, dt);
                fbx[k] = out.force_on_a.x;
                fby[k] = out.force_on_a.y;
                fbz[k] = out.force_on_a.z;
                if constexpr (Rotations) store_torques(k, kin, out);
                broke_now += out.broke_now ? 1 : 0;
                util = std::max(util, out.utilization_sq);
            }
#pragma omp for schedule(static)
            for (std::size_t i = 0; i < n; ++i) {
                double sx = 0, sy = 0, sz = 0, qx = 0, qy = 0, qz = 0;
                for (std::uint32_t e = adj_offset[i]; e < adj_offset[i + 1]; ++e)
                    add_bond_force(adj[e], sx, sy, sz, qx, qy, qz);
                p.fx[i] = sx;
                p.fy[i] = sy;
                p.fz[i] = sz;
                if constexpr (Rotations) {
                    p.tx[i] = qx;
                    p.ty[i] = qy;
                    p.tz[i] = qz;
                }
            }
        }
        broken_bonds += broke_now;
        max_utilization = std::sqrt(util);
        contacts.prepare(p);
        contacts.template apply<Rotations>(p, dt);
        if (probe.present) {
            prepare_probe();
            apply_probe();
        }
        for (std::uint32_t w : reactions_.windows_with_members()) sum_reaction_window(w);
        group_reactions();
        integrate();
        finish_step();
    }

    // Torques of the contact force about each centre (lever r - un/2 along n), plus moments.
    template <class Out>
    static Vec3 torque_on_a(const PairKinematics& kin, const Out& out) {
        const double dist = norm(kin.d);
        const Vec3 nrm = kin.d / dist;
        const double un = kin.ra + kin.rb - dist;
        return cross(nrm, out.force_on_a) * (kin.ra - 0.5 * un) - out.moment_on_b;
    }
    template <class Out>
    static Vec3 torque_on_b(const PairKinematics& kin, const Out& out) {
        const double dist = norm(kin.d);
        const Vec3 nrm = kin.d / dist;
        const double un = kin.ra + kin.rb - dist;
        return cross(nrm, out.force_on_a) * (kin.rb - 0.5 * un) + out.moment_on_b;
    }
    template <class Out>
    void store_torques(std::size_t e, const PairKinematics& kin, const Out& out) {
        const Vec3 ta = torque_on_a(kin, out), tb = torque_on_b(kin, out);
        tax[e] = ta.x;
        tay[e] = ta.y;
        taz[e] = ta.z;
        tbx[e] = tb.x;
        tby[e] = tb.y;
        tbz[e] = tb.z;
    }

    // One incident entry ((buffer index << 1) | side) into a sphere's force and torque sums.
    void add_bond_force(std::uint32_t entry, double& sx, double& sy, double& sz, double& qx, double& qy,
                        double& qz) const {
        const std::uint32_t k = entry >> 1;
        if ((entry & 1u) == 0) {
            sx += fbx[k];
            sy += fby[k];
            sz += fbz[k];
            if constexpr (Rotations) {
                qx += tax[k];
                qy += tay[k];
                qz += taz[k];
            }
        } else {
            sx -= fbx[k];
            sy -= fby[k];
            sz -= fbz[k];
            if constexpr (Rotations) {
                qx += tbx[k];
                qy += tby[k];
                qz += tbz[k];
            }
        }
        (void)qx;
        (void)qy;
        (void)qz;
    }

    // ---- slot kernels ----
    // One pass over the chunks in `order_` (sphere order), block by block: a block's bonds, then the sums and
    // integration of the chunks whose last bond that was (a chunk is summed right after the last chunk owning
    // one of its bonds, so no sphere moves before every bond that reads it is computed). The forces on the
    // owners and on the partners ("back entries") live only in rings of recent chunks that stay in cache (a
    // block for the owners; about one row, or one layer of a multi-layer sheet, for the partners).
    // On T threads `order_` is cut into T ranges, one per thread, of the threads' shares of the work (equal
    // at first, then as ThreadBalance measures the cores' speeds, thread_balance.hpp). A "cross" bond joins
    // two ranges: the thread of its partner's range computes it first thing, before its own spheres move, and
    // flags that it is done; the thread of its owner's range waits for that flag (set long before, normally)
    // before its first block holding such an owner. No barrier inside a step. Every bond's result and every
    // sum's order are independent of T and of the cut: bit-identical on any thread count and any shares.
    // The T threads are a StepTeam (step_team.hpp) kept from step to step, not an OpenMP team: libgomp makes
    // a system call at every fork and join.
    struct Block {
        std::uint32_t bond_begin, bond_end;  // positions in order_
        std::uint32_t sum_begin, sum_end;    // entries of sum_order / sum_entry / sum_back
        bool wait;                           // holds owners of cross bonds: wait for their threads first
    };
    struct CrossIn {                        // the cross bonds one range's thread computes
        std::vector<std::uint32_t> chunks;  // their owners' chunks
        KernelVector<std::uint8_t> lanes;   // per entry and slot: the lanes whose partner is in this range
        std::vector<std::uint32_t> entry;   // per entry: the owner chunk's entry in cross_f
    };
    struct alignas(64) DoneFlag {
        std::atomic<std::uint64_t> step{~std::uint64_t{0}};
    };
    struct Schedule {
        int threads = 0;
        std::vector<std::size_t> range;                    // T + 1 positions
        std::vector<std::vector<Block>> blocks;            // per range
        std::vector<std::uint32_t> sum_order;              // chunks, in the order their sums run
        std::vector<std::uint32_t> sum_entry;              // their entries in the owner-force ring
        std::vector<std::uint32_t> sum_back;               // their blocks in the back-entry ring
        std::size_t ring = 0, back_ring = 0;               // ring lengths [chunks], multiples of kBlockChunks
        KernelVector<std::uint8_t> cross;                  // per position and slot: cross lanes (empty: none)
        std::vector<std::int32_t> cross_index;             // per chunk: its entry in cross_f, or -1
        std::vector<CrossIn> cross_in;                     // per range
        std::vector<std::vector<std::uint32_t>> wait_for;  // per range: the ranges computing its cross bonds
        std::vector<std::vector<std::uint32_t>> reaction_windows;  // per range: group windows inside it
        std::vector<std::uint8_t> reaction_in_pass;  // per window: summed by a range's thread in the pass
        std::unique_ptr<DoneFlag[]> done;            // per range: the step its cross-in bonds are done for
        KernelVector<double> cross_f, cross_t;       // owner forces (torques) of the cross bonds
        std::vector<KernelVector<double>> own_f, own_t;  // per range: the ring of owner forces (torques)
        KernelVector<std::uint32_t> back_entry;  // per slot: index in f_back of the x of its partner's entry
        KernelVector<double> f_back, t_back;     // minus the owner's force; the torque on the partner
    };
    Schedule schedule_;
    std::vector<std::uint32_t> order_;
    ThreadBalance balance_;             // the threads' shares of the pass (the schedule's ranges)
    std::vector<double> fixed_shares_;  // set_thread_shares; empty: adaptive
    std::vector<double> busy_s_;        // per thread, this step: seconds computing (not waiting)
    std::vector<double> on_cpu_s_;      // per thread, this step: of those, seconds it held a core
    struct alignas(64) ThreadOut {      // per thread, this step: bonds broken, largest utilisation^2, speed^2
        std::uint64_t broke = 0;
        double utilization_sq = 0, speed_sq = 0;
    };
    std::vector<ThreadOut> thread_out_;
    mutable std::unique_ptr<StepTeam> team_;  // the pass's threads, kept from step to step

    // Threads of the pass: OpenMP's thread count for the caller (SimulationOptions::threads sets it), one
    // inside a parallel region.
    static int step_threads() {
        return omp_in_parallel() ? 1 : std::max(1, omp_get_max_threads());
    }
    // fn(t) for t < threads, on the team (one thread: on the caller, the team kept for the next pass).
    template <class F>
    void run_on(std::size_t threads, F& fn) const {
        if (threads <= 1) {
            fn(std::size_t{0});
            return;
        }
        if (!team_ || team_->threads() != threads) {
            team_.reset();
            team_ = std::make_unique<StepTeam>(threads);
        }
        team_->run(fn);
    }

    // order_: sphere order. The schedule is correct for any order; interleaving the layers of a multi-layer
    // sheet row by row (shorter reuse distances) measured slower than sphere order (more memory streams).
    void compute_order() {
        order_.resize(layout.chunks);
        for (std::size_t c = 0; c < layout.chunks; ++c) order_[c] = static_cast<std::uint32_t>(c);
    }

    Schedule& schedule_for(int threads) {
        if (balance_.threads() != static_cast<std::size_t>(threads))
            balance_.reset(static_cast<std::size_t>(threads), fixed_shares_);
        if (schedule_.threads == threads) return schedule_;
        const std::vector<double>& share = balance_.shares();
        Schedule s;
        s.threads = threads;
        const std::size_t chunks = layout.chunks, S = layout.owned_slots, Q = layout.back_slots;
        const std::size_t T = static_cast<std::size_t>(threads), K = SlotLayout::kChunk,
                          per_chunk = S * 3 * K;
        auto partner_of = [&](std::size_t c, std::size_t r, std::size_t l) {
            return layout.partner[(c * S + r) * K + l];
        };
        // Ranges of the threads' shares of the work (equal, or as ThreadBalance measured the threads'
        // speeds): a bond is computed by its partner's range, a sphere's sum by its own; a bond between two
        // ranges costs its thread about 1.6 times a bond inside one (remote data). Split once with every bond
        // alike, then again with the bonds that split made cross weighted.
        auto split = [&](const std::vector<double>& work) {
            double total = 0;
            for (std::size_t q = 0; q < chunks; ++q) total += work[order_[q]];
            std::vector<std::size_t> range(T + 1, chunks);
            range[0] = 0;
            double acc = 0, upto = share[0];
            for (std::size_t q = 0, t = 1; q < chunks && t < T; ++q) {
                acc += work[order_[q]];
                while (t < T && acc >= total * upto) {
                    range[t++] = q + 1;
                    if (t < T) upto += share[t - 1];
                }
            }
            return range;
        };
        auto weights = [&](const std::vector<std::size_t>* range) {
            std::vector<std::uint32_t> at(chunks, 0);  // range of each chunk under *range
            if (range)
                for (std::size_t r = 0; r < T; ++r)
                    for (std::size_t q = (*range)[r]; q < (*range)[r + 1]; ++q)
                        at[order_[q]] = static_cast<std::uint32_t>(r);
            std::vector<double> work(chunks, 0);
            for (std::size_t c = 0; c < chunks; ++c) {
                work[c] += 0.4 * static_cast<double>(std::min(K, p.size() - c * K));
                for (std::size_t r = 0; r < S; ++r)
                    for (std::size_t l = 0; l < K; ++l)
                        if (const std::uint32_t b = partner_of(c, r, l); b != SlotLayout::kNone)
                            work[b / K] += (range && at[b / K] != at[c]) ? 1.6 : 1.0;
            }
            return work;
        };
        s.range = split(weights(nullptr));
        if (T > 1) s.range = split(weights(&s.range));
        std::vector<std::uint32_t> pos(chunks), home(chunks), last(chunks);
        for (std::size_t r = 0; r < T; ++r)
            for (std::size_t q = s.range[r]; q < s.range[r + 1]; ++q) {
                pos[order_[q]] = static_cast<std::uint32_t>(q);
                home[order_[q]] = static_cast<std::uint32_t>(r);
            }
        for (std::size_t c = 0; c < chunks; ++c) last[c] = pos[c];
        // Cross bonds, and the position of each chunk's last in-range bond and of its first back entry.
        std::vector<std::uint32_t> first(pos);
        s.cross_index.assign(chunks, -1);
        s.cross_in.resize(T);
        s.wait_for.resize(T);
        if (T > 1) s.cross.assign(chunks * S, 0);
        std::size_t n_cross = 0;
        for (std::size_t c = 0; c < chunks; ++c) {
            std::vector<std::uint8_t> lanes(T * S, 0);
            bool any = false;
            for (std::size_t r = 0; r < S; ++r)
                for (std::size_t l = 0; l < K; ++l) {
                    const std::uint32_t b = partner_of(c, r, l);
                    if (b == SlotLayout::kNone) continue;
                    const std::size_t cb = b / K, t = home[cb];
                    if (t == home[c]) {
                        last[cb] = std::max(last[cb], pos[c]);
                        first[cb] = std::min(first[cb], pos[c]);
                        continue;
                    }
                    first[cb] =
                        std::min(first[cb], static_cast<std::uint32_t>(s.range[t]));  // before the pass
                    lanes[t * S + r] = static_cast<std::uint8_t>(lanes[t * S + r] | (1u << l));
                    s.cross[pos[c] * S + r] = static_cast<std::uint8_t>(s.cross[pos[c] * S + r] | (1u << l));
                    any = true;
                }
            if (!any) continue;
            s.cross_index[c] = static_cast<std::int32_t>(n_cross++);
            for (std::size_t t = 0; t < T; ++t) {
                if (std::all_of(lanes.begin() + t * S, lanes.begin() + (t + 1) * S,
                                [](std::uint8_t m) { return m == 0; }))
                    continue;
                CrossIn& in = s.cross_in[t];
                in.chunks.push_back(static_cast<std::uint32_t>(c));
                in.lanes.insert(in.lanes.end(), lanes.begin() + t * S, lanes.begin() + (t + 1) * S);
                in.entry.push_back(static_cast<std::uint32_t>(s.cross_index[c]));
                auto& w = s.wait_for[home[c]];
                if (std::find(w.begin(), w.end(), t) == w.end()) w.push_back(static_cast<std::uint32_t>(t));
            }
        }
        s.done = std::make_unique<DoneFlag[]>(T);
        // The group reaction windows wholly inside a range are summed by its thread at the end of its pass.
        s.reaction_windows.resize(T);
        s.reaction_in_pass.assign(reactions_.windows(), 0);
        for (std::size_t r = 0; r < T; ++r) {
            s.reaction_windows[r] = reactions_.windows_inside(s.range[r] * K, s.range[r + 1] * K);
            for (std::uint32_t w : s.reaction_windows[r]) s.reaction_in_pass[w] = 1;
        }
        // A chunk's owner forces wait in their ring from its position to its sum, its back entries from its
        // first owner (or the start of the pass, for cross bonds) to its sum: the rings outlast that, with a
        // block of margin (a block computes its bonds before it sums).
        std::size_t delay = 0, lead = 0;
        for (std::size_t c = 0; c < chunks; ++c) {
            delay = std::max<std::size_t>(delay, last[c] - pos[c]);
            lead = std::max<std::size_t>(lead, pos[c] - first[c]);
        }
        auto round_up = [](std::size_t v) { return (v + kBlockChunks - 1) / kBlockChunks * kBlockChunks; };
        s.ring = round_up(delay + 2 * kBlockChunks);
        s.back_ring = round_up(delay + lead + 2 * kBlockChunks);
        auto back_block = [&](std::size_t c) {
            return home[c] * s.back_ring + (pos[c] - s.range[home[c]]) % s.back_ring;
        };
        s.back_entry.assign(chunks * S * K, 0);
        for (std::size_t sl = 0; sl < s.back_entry.size(); ++sl) {
            const std::uint32_t b = layout.partner[sl];
            if (b == SlotLayout::kNone) continue;
            s.back_entry[sl] =
                static_cast<std::uint32_t>((back_block(b / K) * Q + layout.back_rank[sl]) * 3 * K + b % K);
        }
        std::vector<std::vector<std::uint32_t>> due(chunks);
        for (std::size_t c = 0; c < chunks; ++c) due[last[c]].push_back(static_cast<std::uint32_t>(c));
        s.blocks.resize(T);
        for (std::size_t r = 0; r < T; ++r) {
            bool waited = false;
            for (std::size_t q = s.range[r]; q < s.range[r + 1]; q += kBlockChunks) {
                Block b;
                b.bond_begin = static_cast<std::uint32_t>(q);
                b.bond_end = static_cast<std::uint32_t>(std::min(s.range[r + 1], q + kBlockChunks));
                b.sum_begin = static_cast<std::uint32_t>(s.sum_order.size());
                for (std::size_t t = b.bond_begin; t < b.bond_end; ++t)
                    for (std::uint32_t c : due[t]) {
                        s.sum_order.push_back(c);
                        s.sum_entry.push_back(static_cast<std::uint32_t>((pos[c] - s.range[r]) % s.ring));
                        s.sum_back.push_back(static_cast<std::uint32_t>(back_block(c)));
                    }
                b.sum_end = static_cast<std::uint32_t>(s.sum_order.size());
                b.wait = false;
                for (std::size_t t = b.bond_begin; t < b.bond_end && !waited; ++t)
                    b.wait = waited = s.cross_index[order_[t]] >= 0;
                s.blocks[r].push_back(b);
            }
        }
        s.cross_f.assign(n_cross * per_chunk, 0);
        s.own_f.assign(T, KernelVector<double>(s.ring * per_chunk, 0));
        s.f_back.assign(T * s.back_ring * Q * 3 * K, 0);
        if constexpr (Rotations) {
            s.cross_t.assign(s.cross_f.size(), 0);
            s.own_t.assign(T, KernelVector<double>(s.ring * per_chunk, 0));
            s.t_back.assign(s.f_back.size(), 0);
        }
        schedule_ = std::move(s);
        return schedule_;
    }

    void step_slots() {
        const double dt = integ.dt;
        const std::size_t nb = bond_a.size(), n = p.size();
        // Contacts and probe pick their candidates from x_n first: those spheres are integrated last.
        contacts.prepare(p);
        if (probe.present) prepare_probe();
        refresh_deferred();
        const bool parallel = nb + n > kParallelFrom;
        Schedule& sched = schedule_for(parallel ? step_threads() : 1);
        const std::size_t ranges = sched.blocks.size(), S = layout.owned_slots;
        const std::size_t per_chunk = S * 3 * SlotLayout::kChunk;
        const std::uint8_t* cross = sched.cross.empty() ? nullptr : sched.cross.data();
        const std::uint64_t epoch = step_count;
        const bool probe_on = probe.present;
        simd::SlotBondArgs ba{};
        simd::SumIntegrateArgs sa{};
        if (simd_bonds_ || simd_sum_) fill_simd_args(ba, sa);
        ba.back_entry = sched.back_entry.data();
        ba.f_back = sched.f_back.data();
        sa.f_back = sched.f_back.data();
        sa.extra_x = probe_ex_.data();
        sa.extra_y = probe_ey_.data();
        sa.extra_z = probe_ez_.data();
        sa.extra = probe_on ? probe_flag_.data() : nullptr;
        sa.cross_f = sched.cross_f.data();
        sa.cross_index = cross ? sched.cross_index.data() : nullptr;
        sa.cross_mask = cross;
        // The bonds of list entries; lanes by mask (indexed by list entry), owner forces as
        // the AVX-512 sweeps.
        auto bonds = [&](const std::uint32_t* list, std::size_t count, const std::uint8_t* mask, bool want,
                         double* own, double* own_t, const std::uint32_t* own_entry, std::uint64_t& broke,
                         double& u) {
            if constexpr (kSimdCapable) {
                if (simd_bonds_) {
                    simd::BondSweepStats st;
                    if constexpr (simd_law_of<Law> == SimdLaw::Brittle)
                        simd::brittle_bond_sweep(ba, list, count, mask, want, own, own_entry, st);
                    else
                        simd::elastoplastic_bond_sweep(ba, list, count, mask, want, own, own_entry, st);
                    broke += st.broke;
                    u = std::max(u, st.utilization_sq);
                    return;
                }
            }
            bond_sweep_scalar(list, count, mask, want, own, own_t, own_entry, dt, broke, u);
        };
        auto sums = [&](std::size_t b, std::size_t e, const double* own, const double* own_t) {
            const std::uint32_t* list = sched.sum_order.data() + b;
            const std::uint32_t* entry = sched.sum_entry.data() + b;
            const std::uint32_t* back = sched.sum_back.data() + b;
            if constexpr (!Rotations) {
                if (simd_sum_) return simd::sum_and_integrate(sa, list, e - b, own, entry, back);
            }
            return sum_integrate_scalar(list, e - b, own, own_t, entry, back, sched);
        };
        const std::size_t nt = static_cast<std::size_t>(sched.threads);
        busy_s_.assign(nt, 0.0);
        on_cpu_s_.assign(nt, 0.0);
        thread_out_.assign(nt, ThreadOut{});
        const bool sample_cpu = parallel && step_count % ThreadBalance::kCpuSampleSteps == 0;
        const double pass_start = omp_get_wtime();
        auto pass = [&](std::size_t tid) {
            const double start = omp_get_wtime(), start_cpu = sample_cpu ? thread_cpu_seconds() : 0;
            double waited = 0, util = 0, vmax2 = 0;
            std::uint64_t broke_now = 0;
            const std::size_t r0 = ranges * tid / nt, r1 = ranges * (tid + 1) / nt;
            if (probe_on)  // the probe's forces on my spheres, before any of them moves
                for (std::size_t r = r0; r < r1; ++r)
                    probe_forces_of(sched.range[r] * SlotLayout::kChunk,
                                    sched.range[r + 1] * SlotLayout::kChunk);
            for (std::size_t r = r0; r < r1;
                 ++r) {  // the cross bonds into my ranges, before any of my spheres moves
                const CrossIn& in = sched.cross_in[r];
                if (!in.chunks.empty())
                    bonds(in.chunks.data(), in.chunks.size(), in.lanes.data(), true, sched.cross_f.data(),
                          Rotations ? sched.cross_t.data() : nullptr, in.entry.data(), broke_now, util);
                sched.done[r].step.store(epoch, std::memory_order_release);
            }
            for (std::size_t r = r0; r < r1; ++r) {
                double* own = sched.own_f[r].data();
                double* own_t = Rotations ? sched.own_t[r].data() : nullptr;
                const std::size_t start = sched.range[r];
                for (const Block& blk : sched.blocks[r]) {
                    if (blk.wait) {
                        for (std::uint32_t t : sched.wait_for[r])
                            waited += wait_for_flag(sched.done[t].step, epoch);
                    }
                    const std::size_t at = (blk.bond_begin - start) % sched.ring * per_chunk;
                    bonds(order_.data() + blk.bond_begin, blk.bond_end - blk.bond_begin,
                          cross ? cross + blk.bond_begin * S : nullptr, false, own + at,
                          Rotations ? own_t + at : nullptr, nullptr, broke_now, util);
                    vmax2 = std::max(vmax2, sums(blk.sum_begin, blk.sum_end, own, own_t));
                }
                // My spheres' forces are final now, but for the deferred ones'.
                for (std::uint32_t w : sched.reaction_windows[r])
                    if (!reaction_deferred_[w]) sum_reaction_window(w);
            }
            busy_s_[tid] = omp_get_wtime() - start - waited;
            if (sample_cpu) on_cpu_s_[tid] = thread_cpu_seconds() - start_cpu - waited;
            thread_out_[tid] = ThreadOut{broke_now, util, vmax2};
        };
        run_on(nt, pass);
        const double pass_s = omp_get_wtime() - pass_start;
        double util = 0, vmax2 = 0;
        for (const ThreadOut& o : thread_out_) {
            broken_bonds += o.broke;
            util = std::max(util, o.utilization_sq);
            vmax2 = std::max(vmax2, o.speed_sq);
        }
        max_utilization = std::sqrt(util);
        contacts.template apply<Rotations>(p, dt);
        if (probe_on) finish_probe_forces();
        for (std::uint32_t w : reactions_.windows_with_members())
            if (!sched.reaction_in_pass[w] || reaction_deferred_[w]) sum_reaction_window(w);
        group_reactions();
        for (std::uint32_t i : deferred_list) vmax2 = std::max(vmax2, integrate_particle(i));
        max_speed = std::sqrt(vmax2);
        finish_step();
        if (parallel && busy_s_.size() > 1 &&
            balance_.observe(busy_s_.data(), sample_cpu ? on_cpu_s_.data() : nullptr, busy_s_.size(),
                             pass_s)) {
            const double t0 = omp_get_wtime();
            schedule_.threads = 0;  // the next pass runs on ranges of the new shares
            schedule_for(static_cast<int>(busy_s_.size()));
            balance_.rebuilt(omp_get_wtime() - t0);
        }
    }

    // CPU time of the calling thread [s]: what it ran, without the time another process held its core.
    static double thread_cpu_seconds() {
        timespec ts{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
        return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
    }

    // Waits (spinning briefly, then yielding the core) until another thread has published this step's flag;
    // returns the seconds it waited (0 when the flag was already set).
    static double wait_for_flag(const std::atomic<std::uint64_t>& flag, std::uint64_t epoch) {
        if (flag.load(std::memory_order_acquire) == epoch) return 0;
        const double t0 = omp_get_wtime();
        for (unsigned spins = 0; flag.load(std::memory_order_acquire) != epoch; ++spins) {
            if (spins < 4096) {
#if defined(__x86_64__)
                __builtin_ia32_pause();
#endif
            } else {
                std::this_thread::yield();
            }
        }
        return omp_get_wtime() - t0;
    }

    void fill_simd_args(simd::SlotBondArgs& ba, simd::SumIntegrateArgs& sa) {
        ba.x = p.x.data();
        ba.y = p.y.data();
        ba.z = p.z.data();
        ba.vx = p.vx.data();
        ba.vy = p.vy.data();
        ba.vz = p.vz.data();
        ba.radius = p.radius.data();
        ba.uniform_radius = uniform_radius_;
        ba.avoid_granular_ratcheting = ratchet_;
        ba.n = p.size();
        ba.owned_slots = layout.owned_slots;
        ba.partner = layout.partner.data();
        ba.constants = bond_c.data();
        ba.uniform_constants = c_stride == 0;
        if constexpr (kSimdCapable) {
            ba.shear = slot_s.shear.data();
            ba.status = slot_s.status.data();
            if constexpr (simd_law_of<Law> == SimdLaw::Elastoplastic) ba.plastic = slot_s.plastic.data();
        }
        ba.dt = integ.dt;
        sa.x = p.x.data();
        sa.y = p.y.data();
        sa.z = p.z.data();
        sa.vx = p.vx.data();
        sa.vy = p.vy.data();
        sa.vz = p.vz.data();
        sa.fx = p.fx.data();
        sa.fy = p.fy.data();
        sa.fz = p.fz.data();
        sa.inv_mass = p.inv_mass.data();
        sa.group = group_pad.data();
        sa.deferred = deferred_flag.data();
        sa.group_velocity = group_velocity.data();
        sa.n = p.size();
        sa.owned_slots = layout.owned_slots;
        sa.back_slots = layout.back_slots;
        sa.back_lanes = layout.back_lanes.data();
        sa.dt = integ.dt;
        sa.local_damping = integ.local_damping;
        sa.viscous_damping_per_s = integ.viscous_damping_per_s;
    }

    // Bonds owned by the spheres of the listed chunks (lanes as the AVX-512 sweeps select them), each by the
    // law's scalar compute (the reference kernel's arithmetic); owner forces (torques) into own (own_t) by
    // list position, as the AVX-512 sweeps.
    void bond_sweep_scalar(const std::uint32_t* list, std::size_t count, const std::uint8_t* lane_mask,
                           bool want, double* own, double* own_t, const std::uint32_t* own_entry, double dt,
                           std::uint64_t& broke_now, double& util) {
        const std::size_t n = p.size(), S = layout.owned_slots, per_chunk = S * 3 * SlotLayout::kChunk;
        if (own_entry == nullptr) {  // the list's own buffer: every lane written (0 without a bond)
            std::fill(own, own + count * per_chunk, 0.0);
            if constexpr (Rotations) std::fill(own_t, own_t + count * per_chunk, 0.0);
        }
        for (std::size_t ci = 0; ci < count; ++ci) {
            const std::size_t c = list[ci];
            for (std::size_t a = c * SlotLayout::kChunk; a < std::min(n, (c + 1) * SlotLayout::kChunk); ++a) {
                const std::size_t l = a % SlotLayout::kChunk;
                for (std::size_t r = 0; r < S; ++r) {
                    const std::size_t slot = layout.slot(a, r);
                    const std::uint32_t b = layout.partner[slot];
                    if (b == SlotLayout::kNone) break;  // slots are filled in order
                    if (lane_mask != nullptr && (((lane_mask[ci * S + r] >> l) & 1u) != 0) != want) continue;
                    PairKinematics kin;
                    kin.d = {p.x[b] - p.x[a], p.y[b] - p.y[a], p.z[b] - p.z[a]};
                    kin.dv = {p.vx[b] - p.vx[a], p.vy[b] - p.vy[a], p.vz[b] - p.vz[a]};
                    kin.ra = p.radius[a];
                    kin.rb = p.radius[b];
                    kin.avoid_granular_ratcheting = ratchet_;
                    if constexpr (Rotations) {
                        kin.wa = p.angular_velocity(a);
                        kin.wb = p.angular_velocity(b);
                    }
                    State s = slot_s.get(slot);
                    const auto out = Law::template compute<Rotations>(bond_c[slot * c_stride], s, kin, dt);
                    slot_s.set(slot, s);
                    const std::size_t e = own_entry ? own_entry[ci] : ci;
                    const std::size_t v = (e * S + r) * 3 * SlotLayout::kChunk + l,
                                      w = schedule_.back_entry[slot];
                    own[v] = out.force_on_a.x;
                    own[v + 8] = out.force_on_a.y;
                    own[v + 16] = out.force_on_a.z;
                    double* fb = schedule_.f_back.data() + w;
                    fb[0] = -out.force_on_a.x;
                    fb[8] = -out.force_on_a.y;
                    fb[16] = -out.force_on_a.z;
                    if constexpr (Rotations) {
                        const Vec3 ta = torque_on_a(kin, out), tb = torque_on_b(kin, out);
                        own_t[v] = ta.x;
                        own_t[v + 8] = ta.y;
                        own_t[v + 16] = ta.z;
                        double* t = schedule_.t_back.data() + w;
                        t[0] = tb.x;
                        t[8] = tb.y;
                        t[16] = tb.z;
                    }
                    broke_now += out.broke_now ? 1 : 0;
                    util = std::max(util, out.utilization_sq);
                }
            }
        }
    }

    // Force sums of the spheres of the listed chunks (back entries, then own slots: the reference order);
    // integrates those not deferred.
    double sum_integrate_scalar(const std::uint32_t* list, std::size_t count, const double* own,
                                const double* own_t, const std::uint32_t* own_entry,
                                const std::uint32_t* back_entry, Schedule& sched) {
        const std::size_t n = p.size(), S = layout.owned_slots, Q = layout.back_slots;
        double vmax2 = 0;
        for (std::size_t ci = 0; ci < count; ++ci) {
            const std::size_t c = list[ci];
            const std::int32_t xi = sched.cross_index.empty() ? -1 : sched.cross_index[c];
            for (std::size_t i = c * SlotLayout::kChunk; i < std::min(n, (c + 1) * SlotLayout::kChunk); ++i) {
                const std::size_t l = i % SlotLayout::kChunk;
                double sx = 0, sy = 0, sz = 0, qx = 0, qy = 0, qz = 0;
                // The sphere's back entries, q = 0, 1, ... while back_lanes marks its lane (as the AVX-512
                // sum: every bond rewrites its entry each step, the ring's other entries are stale).
                for (std::size_t q = 0; q < Q && ((layout.back_lanes[c * Q + q] >> l) & 1u) != 0; ++q) {
                    const std::size_t e = (back_entry[ci] * Q + q) * 3 * SlotLayout::kChunk + l;
                    const double* f = sched.f_back.data() + e;
                    sx += f[0];
                    sy += f[8];
                    sz += f[16];
                    if constexpr (Rotations) {
                        const double* t = sched.t_back.data() + e;
                        qx += t[0];
                        qy += t[8];
                        qz += t[16];
                    }
                }
                for (std::size_t r = 0; r < S; ++r) {
                    const bool crossed =
                        xi >= 0 && ((sched.cross[c * S + r] >> l) & 1u) != 0;  // position = chunk
                    const double* f =
                        crossed ? sched.cross_f.data() +
                                      (static_cast<std::size_t>(xi) * S + r) * 3 * SlotLayout::kChunk + l
                                : own + (own_entry[ci] * S + r) * 3 * SlotLayout::kChunk + l;
                    sx += f[0];
                    sy += f[8];
                    sz += f[16];
                    if constexpr (Rotations) {
                        const double* t =
                            crossed ? sched.cross_t.data() +
                                          (static_cast<std::size_t>(xi) * S + r) * 3 * SlotLayout::kChunk + l
                                    : own_t + (own_entry[ci] * S + r) * 3 * SlotLayout::kChunk + l;
                        qx += t[0];
                        qy += t[8];
                        qz += t[16];
                    }
                }
                if (probe_flag_[i]) {
                    sx += probe_ex_[i];
                    sy += probe_ey_[i];
                    sz += probe_ez_[i];
                }  // then the probe
                p.fx[i] = sx;
                p.fy[i] = sy;
                p.fz[i] = sz;
                if constexpr (Rotations) {
                    p.tx[i] = qx;
                    p.ty[i] = qy;
                    p.tz[i] = qz;
                }
                if (!deferred_flag[i]) vmax2 = std::max(vmax2, integrate_particle(i));
            }
        }
        return vmax2;
    }

    // Spheres in a candidate contact pair or under the probe: their forces are completed serially.
    void refresh_deferred() {
        if (contacts.rebuilds() == deferred_contacts_rebuilds && probe_builds == deferred_probe_builds)
            return;
        deferred_contacts_rebuilds = contacts.rebuilds();
        deferred_probe_builds = probe_builds;
        for (std::uint32_t i : deferred_list) deferred_flag[i] = 0;
        deferred_list.clear();
        contacts.collect_spheres(deferred_list);
        std::sort(deferred_list.begin(), deferred_list.end());
        deferred_list.erase(std::unique(deferred_list.begin(), deferred_list.end()), deferred_list.end());
        for (std::uint32_t i : deferred_list) deferred_flag[i] = 1;
        std::fill(reaction_deferred_.begin(), reaction_deferred_.end(), 0);
        for (std::uint32_t i : deferred_list) reaction_deferred_[GroupReactionSums::window_of(i)] = 1;
        // Free probe candidates that are not deferred get the probe's force in the pass.
        for (std::uint32_t i : probe_flagged_) {
            probe_flag_[i] = 0;
            probe_ex_[i] = probe_ey_[i] = probe_ez_[i] = 0;
        }
        probe_flagged_.clear();
        if (!probe.present) return;
        probe_f_.assign(probe_candidates.size(), Vec3{});
        probe_e_.assign(probe_candidates.size(), 0);
        probe_touch_.assign(probe_candidates.size(), 0);
        for (std::uint32_t i : probe_candidates)
            if (p.group[i] == 0 && !deferred_flag[i]) {
                probe_flag_[i] = 1;
                probe_flagged_.push_back(i);
            }
    }

    // ---- shared by both kernels ----
    void sum_reaction_window(std::uint32_t w) {
        reactions_.sum_window(w, p.fx.data(), p.fy.data(), p.fz.data());
    }

    // Reaction of each kinematic group (its windows summed this step, group_reaction_sums.hpp), and the work
    // of the boundaries.
    void group_reactions() {
        const double dt = integ.dt;
        for (std::size_t g = 1; g < group_force.size(); ++g) {
            const Vec3 s = reactions_.total(g);
            group_force[g] = s;
            // The machine holds the group against the bonds: it applies -s and does work -s . v dt.
            external_work_J -= dot(s, group_velocity[g]) * dt;
        }
        if (probe.present) external_work_J += -probe.force_z * probe.velocity_z * dt;
    }

    void finish_step() {
        const double dt = integ.dt;
        if (probe.present) {
            probe.face_z += probe.velocity_z * dt;
            keep_out_of_probe();
        }
        time_s += dt;
        ++step_count;
        contacts.advance(max_speed * dt);
    }

    void rebuild_probe_candidates() {
        probe_candidates.clear();
        ++probe_builds;
        const double r_max = contacts.max_radius();
        const double skin =
            contacts.skin() + 2 * std::abs(probe.velocity_z) * integ.dt;  // + one step of probe travel
        const double reach = probe.geometry.radius_m + r_max + skin;
        for (std::size_t i = 0; i < p.size(); ++i) {
            const double dx = p.x[i] - probe.geometry.axis_x, dy = p.y[i] - probe.geometry.axis_y;
            if (dx * dx + dy * dy > reach * reach) continue;
            if (p.z[i] < probe.face_z - r_max - skin - 0.5 * skin) continue;
            probe_candidates.push_back(static_cast<std::uint32_t>(i));
        }
        probe_skin_used = 0;
        probe_face_at_build = probe.face_z;
    }

    // Rebuild the candidate list when the probe or any sphere may have moved half the skin.
    void prepare_probe() {
        if (probe_skin_used + std::abs(probe.face_z - probe_face_at_build) > 0.5 * contacts.skin())
            rebuild_probe_candidates();
        probe_skin_used += max_speed * integ.dt;
    }

    // The probe's force on free sphere i and its penalty energy; false when they do not touch.
    bool probe_force(std::uint32_t i, Vec3& f, double& energy) const {
        if (p.group[i] > 0) return false;
        // A centre more than its radius below the face plane is farther than that from the whole rod (every
        // surface point is at or above the plane), and so is the computed distance: skip it without computing
        // it (the margin covers the rounding of h^2). Exactly the spheres the full test would skip.
        if (probe.face_z - p.z[i] > p.radius[i] * (1 + 1e-9)) return false;
        const Vec3 c{p.x[i], p.y[i], p.z[i]};
        const ProbeDistance pd = probe_distance(probe.geometry, probe.face_z, c);
        const double r = p.radius[i];
        const double overlap = r - pd.signed_distance;
        if (overlap <= 0) return false;
        const double fn = probe.stiffness_N_m * overlap;  // penalty spring along the surface normal
        f = pd.outward * fn;
        if (probe.tan_phi > 0) {
            // Friction without history: viscous-regularised Coulomb opposing the tangential slip velocity.
            Vec3 v_rel{p.vx[i], p.vy[i], p.vz[i] - probe.velocity_z};
            Vec3 vt = v_rel - pd.outward * dot(v_rel, pd.outward);
            const double vtn = norm(vt);
            if (vtn > 0) f -= vt * (probe.tan_phi * fn / vtn);
        }
        energy = 0.5 * fn * overlap;
        return true;
    }

    void apply_probe() {
        double fz = 0, energy = 0;
        for (std::uint32_t i : probe_candidates) {
            Vec3 f;
            double e = 0;
            if (!probe_force(i, f, e)) continue;
            p.fx[i] += f.x;
            p.fy[i] += f.y;
            p.fz[i] += f.z;
            fz -= f.z;
            energy += e;
        }
        probe.force_z = fz;  // > 0 when the spheres push the probe up (it pushes them down)
        probe_energy_J = energy;
    }

    // Slot kernels: the probe's forces on the candidates of spheres [i0, i1), computed before the pass (they
    // need only x_n, v_n) and added to the bond sums there (probe_extra_), as the reference adds them after.
    void probe_forces_of(std::size_t i0, std::size_t i1) {
        auto lo = std::lower_bound(probe_candidates.begin(), probe_candidates.end(),
                                   static_cast<std::uint32_t>(i0));
        auto hi =
            std::lower_bound(lo, probe_candidates.end(), static_cast<std::uint32_t>(std::min(i1, p.size())));
        for (auto it = lo; it != hi; ++it) {
            const std::size_t k = static_cast<std::size_t>(it - probe_candidates.begin());
            const std::uint32_t i = *it;
            Vec3 f;
            double e = 0;
            probe_touch_[k] = probe_force(i, f, e) ? 1 : 0;
            probe_f_[k] = probe_touch_[k] ? f : Vec3{};
            probe_e_[k] = e;
            if (probe_flag_[i]) {
                probe_ex_[i] = probe_f_[k].x;
                probe_ey_[i] = probe_f_[k].y;
                probe_ez_[i] = probe_f_[k].z;
            }
        }
    }

    // After the pass: the probe's force and energy summed in candidate order (the reference's), and the
    // forces on the deferred candidates (contact spheres) added after their contacts, as the reference does.
    void finish_probe_forces() {
        double fz = 0, energy = 0;
        for (std::size_t k = 0; k < probe_candidates.size(); ++k) {
            if (!probe_touch_[k]) continue;
            const std::uint32_t i = probe_candidates[k];
            const Vec3& f = probe_f_[k];
            if (!probe_flag_[i]) {
                p.fx[i] += f.x;
                p.fy[i] += f.y;
                p.fz[i] += f.z;
            }
            fz -= f.z;
            energy += probe_e_[k];
        }
        probe.force_z = fz;
        probe_energy_J = energy;
    }

    // A centre that ended a step inside the rod is put back on its surface and loses its inward velocity, so
    // no sphere can tunnel through however hard it is pushed (the penalty alone cannot promise that).
    void keep_out_of_probe() {
        for (std::uint32_t i : probe_candidates) {
            if (p.group[i] > 0) continue;
            if (p.z[i] < probe.face_z) continue;  // below the face plane (h < 0): outside the rod
            const Vec3 c{p.x[i], p.y[i], p.z[i]};
            const ProbeDistance pd = probe_distance(probe.geometry, probe.face_z, c);
            if (pd.signed_distance >= 0) continue;
            const Vec3 q = c + pd.outward * (-pd.signed_distance);
            p.x[i] = q.x;
            p.y[i] = q.y;
            p.z[i] = q.z;
            const Vec3 v_rel{p.vx[i], p.vy[i], p.vz[i] - probe.velocity_z};
            const double vn = dot(v_rel, pd.outward);
            if (vn < 0) {
                p.vx[i] -= vn * pd.outward.x;
                p.vy[i] -= vn * pd.outward.y;
                p.vz[i] -= vn * pd.outward.z;
            }
        }
    }

    // Leapfrog with Cundall local damping for sphere i (kinematic: its group's velocity); returns |v|^2.
    double integrate_particle(std::size_t i) {
        const double dt = integ.dt, lambda = integ.local_damping, c_visc = integ.viscous_damping_per_s;
        auto damp = [&](double a, double v) {  // YADE NewtonIntegrator::cundallDamping2nd
            const double s = a * (v + 0.5 * dt * a);
            const double sign = static_cast<double>(s > 0) - static_cast<double>(s < 0);  // branch-free sign
            return a * (1 - lambda * sign);
        };
        const std::uint8_t g = p.group[i];
        if (g == 0) {
            const double im = p.inv_mass[i];
            double ax = p.fx[i] * im - c_visc * p.vx[i];
            double ay = p.fy[i] * im - c_visc * p.vy[i];
            double az = p.fz[i] * im - c_visc * p.vz[i];
            if (lambda != 0) {
                ax = damp(ax, p.vx[i]);
                ay = damp(ay, p.vy[i]);
                az = damp(az, p.vz[i]);
            }
            p.vx[i] += ax * dt;
            p.vy[i] += ay * dt;
            p.vz[i] += az * dt;
            if constexpr (Rotations) {
                const double ii = p.inv_inertia[i];
                double bx = p.tx[i] * ii - c_visc * p.wx[i];
                double by = p.ty[i] * ii - c_visc * p.wy[i];
                double bz = p.tz[i] * ii - c_visc * p.wz[i];
                if (lambda != 0) {
                    bx = damp(bx, p.wx[i]);
                    by = damp(by, p.wy[i]);
                    bz = damp(bz, p.wz[i]);
                }
                p.wx[i] += bx * dt;
                p.wy[i] += by * dt;
                p.wz[i] += bz * dt;
            }
        } else {
            const Vec3& v = group_velocity[g];
            p.vx[i] = v.x;
            p.vy[i] = v.y;
            p.vz[i] = v.z;
            if constexpr (Rotations) {
                p.wx[i] = 0;
                p.wy[i] = 0;
                p.wz[i] = 0;
            }
        }
        p.x[i] += p.vx[i] * dt;
        p.y[i] += p.vy[i] * dt;
        p.z[i] += p.vz[i] * dt;
        return p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
    }

    void integrate() {
        const std::size_t n = p.size();
        double vmax2 = 0;
#pragma omp parallel for schedule(static) reduction(max : vmax2) if (n > kParallelFrom)
        for (std::size_t i = 0; i < n; ++i) vmax2 = std::max(vmax2, integrate_particle(i));
        max_speed = std::sqrt(vmax2);
    }
};

}  // namespace gmdem
