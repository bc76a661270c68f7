#pragma once
// The slot kernels' two sweeps in scalar code, with the contract of their AVX-512 versions
// (bond_kernel_avx512.cpp): the bonds owned by a list of chunks, each by the law's scalar compute (the
// reference kernel's arithmetic), and the force sums of a list of chunks in the reference order, each
// integrated unless deferred. Any law runs on them, with or without rotations.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/core/contact_kinematics.hpp"
#include "engine/core/leapfrog_integrator.hpp"
#include "engine/core/particles.hpp"
#include "engine/core/probe_contact.hpp"
#include "engine/core/reference_kernel.hpp"
#include "engine/core/slot_bond_states.hpp"
#include "engine/core/slot_layout.hpp"
#include "engine/core/slot_schedule.hpp"

namespace gmdem {

template <class Law, bool Rotations>
struct ScalarSlotBonds {
    using Constants = typename Law::Constants;
    using State = typename Law::State;
    const Particles& p;
    const SlotLayout& layout;
    SlotStates<State>& states;
    const Constants* constants;  // per flat slot, or one (stride 0)
    std::size_t constants_stride;
    bool avoid_granular_ratcheting;
    SlotSchedule& sched;  // its back-entry ring receives the partners' forces
    double dt;

    // Bonds owned by the spheres of the listed chunks whose lanes lane_mask selects (== want; all when null);
    // owner forces (torques) into own (own_t) by list position, or at own_entry[position] when given.
    void sweep(const std::uint32_t* list, std::size_t count, const std::uint8_t* lane_mask, bool want,
               double* own, double* own_t, const std::uint32_t* own_entry, std::uint64_t& broke_now,
               double& util) const {
        constexpr std::size_t K = SlotLayout::kChunk;
        const std::size_t n = p.size(), S = layout.owned_slots, per_chunk = S * 3 * K;
        if (own_entry == nullptr) {  // the list's own buffer: every lane written (0 without a bond)
            std::fill(own, own + count * per_chunk, 0.0);
            if constexpr (Rotations) std::fill(own_t, own_t + count * per_chunk, 0.0);
        }
        for (std::size_t ci = 0; ci < count; ++ci) {
            const std::size_t c = list[ci];
            for (std::size_t a = c * K; a < std::min(n, (c + 1) * K); ++a) {
                const std::size_t l = a % K;
                for (std::size_t r = 0; r < S; ++r) {
                    const std::size_t slot = layout.slot(a, r);
                    const std::uint32_t b = layout.partner[slot];
                    if (b == SlotLayout::kNone) break;  // slots are filled in order
                    if (lane_mask != nullptr && (((lane_mask[ci * S + r] >> l) & 1u) != 0) != want) continue;
                    const PairKinematics kin = bond_kinematics<Rotations>(p, static_cast<std::uint32_t>(a), b,
                                                                          avoid_granular_ratcheting);
                    State s = states.get(slot);
                    const auto out =
                        Law::template compute<Rotations>(constants[slot * constants_stride], s, kin, dt);
                    states.set(slot, s);
                    const std::size_t e = own_entry ? own_entry[ci] : ci;
                    const std::size_t v = (e * S + r) * 3 * K + l, w = sched.back_entry[slot];
                    own[v] = out.force_on_a.x;
                    own[v + 8] = out.force_on_a.y;
                    own[v + 16] = out.force_on_a.z;
                    double* fb = sched.f_back.data() + w;
                    fb[0] = -out.force_on_a.x;
                    fb[8] = -out.force_on_a.y;
                    fb[16] = -out.force_on_a.z;
                    if constexpr (Rotations) {
                        const Vec3 ta = bond_torque_on_a(kin, out), tb = bond_torque_on_b(kin, out);
                        own_t[v] = ta.x;
                        own_t[v + 8] = ta.y;
                        own_t[v + 16] = ta.z;
                        double* t = sched.t_back.data() + w;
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
};

template <bool Rotations>
struct ScalarSlotSums {
    Particles& p;
    const SlotLayout& layout;
    const SlotSchedule& sched;
    const ProbeContact& probe;  // the probe's forces added in the pass
    const std::vector<std::uint8_t>& deferred_flag;
    const Integration& integ;
    const std::vector<Vec3>& group_velocity;

    // Force sums of the spheres of the listed chunks (back entries, then own slots: the reference order, then
    // the probe); integrates those not deferred and returns their largest |v|^2.
    double sum_and_integrate(const std::uint32_t* list, std::size_t count, const double* own,
                             const double* own_t, const std::uint32_t* own_entry,
                             const std::uint32_t* back_entry) const {
        constexpr std::size_t K = SlotLayout::kChunk;
        const std::size_t n = p.size(), S = layout.owned_slots, Q = layout.back_slots;
        const std::uint8_t* probe_flag = probe.pass_flag();
        const double *probe_fx = probe.pass_force_x(), *probe_fy = probe.pass_force_y(),
                     *probe_fz = probe.pass_force_z();
        double vmax2 = 0;
        for (std::size_t ci = 0; ci < count; ++ci) {
            const std::size_t c = list[ci];
            const std::int32_t xi = sched.cross_index.empty() ? -1 : sched.cross_index[c];
            for (std::size_t i = c * K; i < std::min(n, (c + 1) * K); ++i) {
                const std::size_t l = i % K;
                double sx = 0, sy = 0, sz = 0, qx = 0, qy = 0, qz = 0;
                // The sphere's back entries, q = 0, 1, ... while back_lanes marks its lane (as the AVX-512
                // sum: every bond rewrites its entry each step, the ring's other entries are stale).
                for (std::size_t q = 0; q < Q && ((layout.back_lanes[c * Q + q] >> l) & 1u) != 0; ++q) {
                    const std::size_t e = (back_entry[ci] * Q + q) * 3 * K + l;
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
                        crossed ? sched.cross_f.data() + (static_cast<std::size_t>(xi) * S + r) * 3 * K + l
                                : own + (own_entry[ci] * S + r) * 3 * K + l;
                    sx += f[0];
                    sy += f[8];
                    sz += f[16];
                    if constexpr (Rotations) {
                        const double* t = crossed ? sched.cross_t.data() +
                                                        (static_cast<std::size_t>(xi) * S + r) * 3 * K + l
                                                  : own_t + (own_entry[ci] * S + r) * 3 * K + l;
                        qx += t[0];
                        qy += t[8];
                        qz += t[16];
                    }
                }
                if (probe_flag[i]) {
                    sx += probe_fx[i];
                    sy += probe_fy[i];
                    sz += probe_fz[i];
                }
                p.fx[i] = sx;
                p.fy[i] = sy;
                p.fz[i] = sz;
                if constexpr (Rotations) {
                    p.tx[i] = qx;
                    p.ty[i] = qy;
                    p.tz[i] = qz;
                }
                if (!deferred_flag[i])
                    vmax2 = std::max(vmax2, integrate_sphere<Rotations>(p, integ, group_velocity, i));
            }
        }
        return vmax2;
    }
};

}  // namespace gmdem
