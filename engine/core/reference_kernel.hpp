#pragma once
// BondedModel's reference kernel (bond_kernel.hpp): the bond list as given, each bond's force into per-bond
// buffers (parallel over bonds), a CSR gather in which each sphere sums its bonds in ascending bond order
// (parallel over spheres, so bit-identical on any thread count), then unbonded contacts and the probe
// serially, then one integration sweep. The slot kernels (slot_kernel.hpp) reproduce its numbers.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "engine/core/bond_kernel.hpp"
#include "engine/core/contact_kinematics.hpp"
#include "engine/core/particles.hpp"
#include "engine/core/vec3.hpp"

namespace gmdem {

template <class Law, bool Rotations>
class BondedModel;

// Torques of a bond's contact force about each centre (lever r - un/2 along n), plus its moments. n is
// pair_frame's (contact_kinematics.hpp): one division, three products.
template <class Out>
Vec3 bond_torque_on_a(const PairKinematics& kin, const Out& out) {
    const double dist = norm(kin.d);
    const Vec3 nrm = kin.d * (1.0 / dist);
    const double un = kin.ra + kin.rb - dist;
    return cross(nrm, out.force_on_a) * (kin.ra - 0.5 * un) - out.moment_on_b;
}
template <class Out>
Vec3 bond_torque_on_b(const PairKinematics& kin, const Out& out) {
    const double dist = norm(kin.d);
    const Vec3 nrm = kin.d * (1.0 / dist);
    const double un = kin.ra + kin.rb - dist;
    return cross(nrm, out.force_on_a) * (kin.rb - 0.5 * un) + out.moment_on_b;
}

// The relative motion of bond (a, b) at the current state, as every kernel's scalar law call reads it.
template <bool Rotations>
PairKinematics bond_kinematics(const Particles& p, std::uint32_t a, std::uint32_t b,
                               bool avoid_granular_ratcheting) {
    PairKinematics kin;
    kin.d = {p.x[b] - p.x[a], p.y[b] - p.y[a], p.z[b] - p.z[a]};
    kin.dv = {p.vx[b] - p.vx[a], p.vy[b] - p.vy[a], p.vz[b] - p.vz[a]};
    kin.ra = p.radius[a];
    kin.rb = p.radius[b];
    kin.avoid_granular_ratcheting = avoid_granular_ratcheting;
    if constexpr (Rotations) {
        kin.wa = p.angular_velocity(a);
        kin.wb = p.angular_velocity(b);
    }
    return kin;
}

template <class Law, bool Rotations>
class ReferenceKernel {
  public:
    using Constants = typename Law::Constants;
    using State = typename Law::State;
    using Model = BondedModel<Law, Rotations>;

    // per_bond: each bond's constants; uniform: all equal (one copy is kept, read with stride 0).
    void init(std::vector<Constants> per_bond, bool uniform) {
        const std::size_t nb = per_bond.size();
        stride_ = uniform ? 0 : 1;
        constants_ = std::move(per_bond);
        if (uniform && nb > 0) constants_.resize(1);
        states_.assign(nb, State{});
        fx_.assign(nb, 0);
        fy_.assign(nb, 0);
        fz_.assign(nb, 0);
        if constexpr (Rotations) {
            tax_.assign(nb, 0);
            tay_.assign(nb, 0);
            taz_.assign(nb, 0);
            tbx_.assign(nb, 0);
            tby_.assign(nb, 0);
            tbz_.assign(nb, 0);
        }
    }

    const Constants& constants(std::size_t k) const { return constants_[k * stride_]; }
    const State& state(std::size_t k) const { return states_[k]; }

    void step(Model& m) {
        Particles& p = m.p_;
        const double dt = m.integ_.dt;
        const std::size_t nb = m.bond_a_.size(), n = p.size();
        std::uint64_t broke_now = 0;
        double util = 0;
#pragma omp parallel if (nb + n > kParallelFromWork)
        {
#pragma omp for schedule(static) reduction(+ : broke_now) reduction(max : util)
            for (std::size_t k = 0; k < nb; ++k) {
                const PairKinematics kin =
                    bond_kinematics<Rotations>(p, m.bond_a_[k], m.bond_b_[k], m.avoid_ratcheting_);
                const auto out =
                    Law::template compute<Rotations>(constants_[k * stride_], states_[k], kin, dt);
                fx_[k] = out.force_on_a.x;
                fy_[k] = out.force_on_a.y;
                fz_[k] = out.force_on_a.z;
                if constexpr (Rotations) store_torques(k, kin, out);
                broke_now += out.broke_now ? 1 : 0;
                util = std::max(util, out.utilization_sq);
            }
#pragma omp for schedule(static)
            for (std::size_t i = 0; i < n; ++i) {
                double sx = 0, sy = 0, sz = 0, qx = 0, qy = 0, qz = 0;
                for (std::uint32_t e = m.bonds_of_sphere_offset_[i]; e < m.bonds_of_sphere_offset_[i + 1];
                     ++e)
                    add_bond_force(m.bonds_of_sphere_[e], sx, sy, sz, qx, qy, qz);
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
        m.broken_bonds_ += broke_now;
        m.max_utilization_ = std::sqrt(util);
        m.contacts_.prepare(p);
        m.contacts_.template apply<Rotations>(p, dt);
        if (m.probe_.present()) {
            m.probe_.prepare(p, m.contacts_, dt, m.max_speed_);
            m.probe_.apply(p);
        }
        for (std::uint32_t w : m.reactions_.windows_with_members()) m.sum_reaction_window(w);
        m.group_reactions();
        m.integrate_all();
        m.finish_step();
    }

    std::size_t memory_bytes() const {
        auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
        std::size_t b = bytes(constants_) + bytes(states_);
        for (const auto* v : {&fx_, &fy_, &fz_, &tax_, &tay_, &taz_, &tbx_, &tby_, &tbz_}) b += bytes(*v);
        return b;
    }
    // This kernel's share of BondedModel::step_traffic_bytes: constants, bond list, adjacency, states (read
    // and written) and the per-bond force buffers (written, read by a and b; torques read by one).
    std::size_t step_traffic_bytes(const Model& m) const {
        auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
        std::size_t b = bytes(constants_);
        b += bytes(m.bond_a_) + bytes(m.bond_b_) + bytes(m.bonds_of_sphere_) +
             bytes(m.bonds_of_sphere_offset_) + 2 * bytes(states_);
        for (const auto* v : {&fx_, &fy_, &fz_}) b += 3 * bytes(*v);
        for (const auto* v : {&tax_, &tay_, &taz_, &tbx_, &tby_, &tbz_}) b += 2 * bytes(*v);
        return b;
    }

  private:
    std::vector<Constants> constants_;                       // per bond, or one when all are equal
    std::size_t stride_ = 1;                                 // 0 when one copy is shared
    std::vector<State> states_;                              // per bond
    std::vector<double> fx_, fy_, fz_;                       // per bond: the force on its sphere a [N]
    std::vector<double> tax_, tay_, taz_, tbx_, tby_, tbz_;  // per bond: the torques on a and b [N m]

    template <class Out>
    void store_torques(std::size_t e, const PairKinematics& kin, const Out& out) {
        const Vec3 ta = bond_torque_on_a(kin, out), tb = bond_torque_on_b(kin, out);
        tax_[e] = ta.x;
        tay_[e] = ta.y;
        taz_[e] = ta.z;
        tbx_[e] = tb.x;
        tby_[e] = tb.y;
        tbz_[e] = tb.z;
    }

    // One incident entry ((bond << 1) | side) into a sphere's force and torque sums.
    void add_bond_force(std::uint32_t entry, double& sx, double& sy, double& sz, double& qx, double& qy,
                        double& qz) const {
        const std::uint32_t k = entry >> 1;
        if ((entry & 1u) == 0) {
            sx += fx_[k];
            sy += fy_[k];
            sz += fz_[k];
            if constexpr (Rotations) {
                qx += tax_[k];
                qy += tay_[k];
                qz += taz_[k];
            }
        } else {
            sx -= fx_[k];
            sy -= fy_[k];
            sz -= fz_[k];
            if constexpr (Rotations) {
                qx += tbx_[k];
                qy += tby_[k];
                qz += tbz_[k];
            }
        }
        (void)qx;
        (void)qy;
        (void)qz;
    }
};

}  // namespace gmdem
