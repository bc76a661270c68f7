#pragma once
// BondedModel's slot kernels (bond_kernel.hpp): bonds in the slot layout (slot_layout.hpp), one pass per step
// as slot_schedule.hpp plans it, each block's bond sweep (AVX-512 for the brittle and elastoplastic law
// families, bond_kernel_avx512.cpp, or the law's scalar compute, slot_kernel_scalar.hpp) followed by the sums
// and integration of the chunks it completed. Spheres that unbonded contacts or the probe may touch this
// step ("deferred") get their bond sum in the pass and are integrated after contacts and probe have added to
// it, serially, as in the reference kernel. Bit-identical to the reference on any thread count.
// The pass runs on a StepTeam (step_team.hpp) kept from step to step, not an OpenMP team: libgomp makes a
// system call at every fork and join.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <ctime>
#include <memory>
#include <thread>
#include <vector>

#include <omp.h>

#include "engine/core/bond_kernel.hpp"
#include "engine/core/slot_bond_states.hpp"
#include "engine/core/slot_kernel_scalar.hpp"
#include "engine/core/slot_layout.hpp"
#include "engine/core/slot_schedule.hpp"
#include "engine/core/step_team.hpp"
#include "engine/core/thread_balance.hpp"

namespace gmdem {

template <class Law, bool Rotations>
class BondedModel;

template <class Law, bool Rotations>
class SlotKernel {
  public:
    using Constants = typename Law::Constants;
    using State = typename Law::State;
    using Model = BondedModel<Law, Rotations>;
    // The moment law's AVX-512 sweep needs rotations, which moments always have (bond_law_registry.cpp).
    static constexpr bool kSimdCapable =
        simd_law_of<Law> != SimdLaw::None && (Rotations || simd_law_of<Law> != SimdLaw::BrittleMoments);

    // Builds the slot layout; false when the bond list does not allow it (not sorted by (a, b), a < b).
    bool build_layout(std::size_t spheres, const std::vector<std::uint32_t>& a,
                      const std::vector<std::uint32_t>& b) {
        layout_.build(spheres, a, b);
        return layout_.usable;
    }

    // simd: the AVX-512 sweeps where they apply (the bonds only for the laws they cover).
    void init(Model& m, const std::vector<Constants>& per_bond, bool uniform, bool simd) {
        const std::size_t nb = per_bond.size(), ns = layout_.slots();
        simd_bonds_ = simd && kSimdCapable;
        simd_sum_ = simd;
        stride_ = uniform ? 0 : 1;
        if (uniform) {
            constants_.assign(nb > 0 ? 1 : 0, nb > 0 ? per_bond[0] : Constants{});
        } else {
            constants_.assign(
                ns, per_bond.empty() ? Constants{} : per_bond[0]);  // unused slots: any valid constants
            for (std::size_t k = 0; k < nb; ++k) constants_[layout_.slot_of_bond[k]] = per_bond[k];
        }
        states_.assign(ns);
        deferred_flag_.assign(layout_.n_pad, 0);
        m.probe_.init_pass_arrays(layout_.n_pad);
        const Particles& p = m.p_;
        uniform_radius_ =
            std::all_of(p.radius.begin(), p.radius.end(), [&](double r) { return r == p.radius[0]; });
        // Sphere order. The schedule is correct for any order; interleaving the layers of a multi-layer sheet
        // row by row (shorter reuse distances) measured slower than sphere order (more memory streams).
        pass_order_.resize(layout_.chunks);
        for (std::size_t c = 0; c < layout_.chunks; ++c) pass_order_[c] = static_cast<std::uint32_t>(c);
        group_padded_.assign(layout_.n_pad, 0);
        std::copy(p.group.begin(), p.group.end(), group_padded_.begin());
        reaction_deferred_.assign(m.reactions_.windows(), 0);
    }

    const Constants& constants(std::size_t k) const {
        return stride_ == 0 ? constants_[0] : constants_[layout_.slot_of_bond[k]];
    }
    State state(std::size_t k) const { return states_.get(layout_.slot_of_bond[k]); }
    const char* description() const { return simd_bonds_ ? "simd" : "simd-sum"; }

    void set_thread_shares(const std::vector<double>& shares) {
        fixed_shares_ = shares;
        balance_.reset(0);
        schedule_.threads = 0;  // rebuilt at the next step
    }
    const ThreadBalance& thread_balance() const { return balance_; }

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

    void step(Model& m) {
        Particles& p = m.p_;
        // Contacts and probe pick their candidates from x_n first: those spheres are integrated last.
        m.contacts_.prepare(p);
        if (m.probe_.present()) m.probe_.prepare(p, m.contacts_, m.integ_.dt, m.max_speed_);
        refresh_deferred(m);
        const bool parallel = m.bond_a_.size() + p.size() > kParallelFromWork;
        Pass pass = start_pass(m, schedule_for(m, parallel ? Model::step_threads() : 1));
        pass.sample_cpu = parallel && m.step_count_ % ThreadBalance::kCpuSampleSteps == 0;
        const std::size_t nt = static_cast<std::size_t>(pass.sched.threads);
        busy_s_.assign(nt, 0.0);
        on_cpu_s_.assign(nt, 0.0);
        thread_out_.assign(nt, ThreadOut{});
        const double pass_start = omp_get_wtime();
        auto run_thread = [&](std::size_t tid) { run_pass_of_thread(m, pass, tid); };
        run_on(nt, run_thread);
        const double pass_s = omp_get_wtime() - pass_start;
        double util = 0, vmax2 = 0;
        for (const ThreadOut& o : thread_out_) {
            m.broken_bonds_ += o.broke;
            util = std::max(util, o.utilization_sq);
            vmax2 = std::max(vmax2, o.speed_sq);
        }
        m.max_utilization_ = std::sqrt(util);
        m.contacts_.template apply<Rotations>(p, m.integ_.dt);
        if (m.probe_.present()) m.probe_.finish_forces(p);
        for (std::uint32_t w : m.reactions_.windows_with_members())
            if (!pass.sched.reaction_in_pass[w] || reaction_deferred_[w]) m.sum_reaction_window(w);
        m.group_reactions();
        for (std::uint32_t i : deferred_spheres_) vmax2 = std::max(vmax2, m.integrate_one(i));
        m.max_speed_ = std::sqrt(vmax2);
        m.finish_step();
        if (parallel && busy_s_.size() > 1 &&
            balance_.observe(busy_s_.data(), pass.sample_cpu ? on_cpu_s_.data() : nullptr, busy_s_.size(),
                             pass_s)) {
            const double t0 = omp_get_wtime();
            schedule_.threads = 0;  // the next pass runs on ranges of the new shares
            schedule_for(m, static_cast<int>(busy_s_.size()));
            balance_.rebuilt(omp_get_wtime() - t0);
        }
    }

    std::size_t memory_bytes() const {
        auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
        return bytes(constants_) + states_.memory_bytes() + schedule_.memory_bytes() + bytes(pass_order_) +
               bytes(deferred_flag_) + bytes(group_padded_) + bytes(deferred_spheres_) +
               layout_.memory_bytes();
    }
    // This kernel's share of BondedModel::step_traffic_bytes: constants, the layout but its bond index, the
    // states (read and written), the deferred flags and the back-entry index. The force rings stay in cache.
    std::size_t step_traffic_bytes() const {
        auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
        std::size_t b = bytes(constants_);
        b += layout_.memory_bytes() - bytes(layout_.slot_of_bond) + 2 * states_.memory_bytes() +
             bytes(deferred_flag_);
        return b + bytes(schedule_.back_entry);
    }

  private:
    SlotLayout layout_;
    std::vector<Constants> constants_;  // per flat slot, or one when all bonds are equal
    std::size_t stride_ = 1;            // 0 when one copy is shared
    SlotStates<State> states_;          // per flat slot
    bool simd_bonds_ = false, simd_sum_ = false, uniform_radius_ = false;
    SlotSchedule schedule_;
    std::vector<std::uint32_t> pass_order_;  // chunks in the order the pass visits them
    ThreadBalance balance_;                  // the threads' shares of the pass (the schedule's ranges)
    std::vector<double> fixed_shares_;       // set_thread_shares; empty: adaptive
    std::vector<double> busy_s_;             // per thread, this step: seconds computing (not waiting)
    std::vector<double> on_cpu_s_;           // per thread, this step: of those, seconds it held a core
    struct alignas(64) ThreadOut {  // per thread, this step: bonds broken, largest utilisation^2, speed^2
        std::uint64_t broke = 0;
        double utilization_sq = 0, speed_sq = 0;
    };
    std::vector<ThreadOut> thread_out_;
    mutable std::unique_ptr<StepTeam> team_;  // the pass's threads, kept from step to step
    // Deferred spheres: in a candidate contact pair or under the probe; n_pad flags, and the list.
    std::vector<std::uint8_t> deferred_flag_, group_padded_;
    std::vector<std::uint32_t> deferred_spheres_;
    std::vector<std::uint8_t> reaction_deferred_;  // per group window: holds a deferred sphere
    std::size_t deferred_at_contact_rebuilds_ = static_cast<std::size_t>(-1),
                deferred_at_probe_builds_ = static_cast<std::size_t>(-1);

    // What one step's pass reads: the plan, the AVX-512 sweeps' arguments and the scalar sweeps.
    struct Pass {
        SlotSchedule& sched;
        simd::SlotBondArgs ba;
        simd::SumIntegrateArgs sa;
        ScalarSlotBonds<Law, Rotations> scalar_bonds;
        ScalarSlotSums<Rotations> scalar_sums;
        const std::uint8_t* cross;
        std::uint64_t epoch;
        bool sample_cpu = false;
    };

    SlotSchedule& schedule_for(const Model& m, int threads) {
        if (balance_.threads() != static_cast<std::size_t>(threads))
            balance_.reset(static_cast<std::size_t>(threads), fixed_shares_);
        if (schedule_.threads == threads) return schedule_;
        schedule_ = build_slot_schedule(layout_, pass_order_, balance_.shares(), m.reactions_, m.p_.size(),
                                        threads, Rotations);
        return schedule_;
    }

    Pass start_pass(Model& m, SlotSchedule& sched) {
        Pass pass{
            sched,
            {},
            {},
            {m.p_, layout_, states_, constants_.data(), stride_, m.avoid_ratcheting_, schedule_, m.integ_.dt},
            {m.p_, layout_, sched, m.probe_, deferred_flag_, m.integ_, m.group_velocity_},
            sched.cross.empty() ? nullptr : sched.cross.data(),
            m.step_count_};
        if (simd_bonds_ || simd_sum_) fill_simd_args(m, pass.ba, pass.sa);
        pass.ba.back_entry = sched.back_entry.data();
        pass.ba.f_back = sched.f_back.data();
        pass.sa.f_back = sched.f_back.data();
        if constexpr (Rotations) {
            pass.ba.t_back = sched.t_back.data();
            pass.sa.t_back = sched.t_back.data();
            pass.sa.cross_t = sched.cross_t.data();
        }
        pass.sa.extra_x = m.probe_.pass_force_x();
        pass.sa.extra_y = m.probe_.pass_force_y();
        pass.sa.extra_z = m.probe_.pass_force_z();
        pass.sa.extra = m.probe_.present() ? m.probe_.pass_flag() : nullptr;
        pass.sa.cross_f = sched.cross_f.data();
        pass.sa.cross_index = pass.cross ? sched.cross_index.data() : nullptr;
        pass.sa.cross_mask = pass.cross;
        return pass;
    }

    // Thread tid's share of the pass: the probe's forces and the cross bonds into its ranges first (before
    // any of its spheres moves), then its ranges block by block, then the group windows inside them.
    void run_pass_of_thread(Model& m, Pass& pass, std::size_t tid) {
        SlotSchedule& sched = pass.sched;
        const std::size_t nt = static_cast<std::size_t>(sched.threads), ranges = sched.blocks.size();
        const std::size_t S = layout_.owned_slots, per_chunk = S * 3 * SlotLayout::kChunk;
        const double start = omp_get_wtime(), start_cpu = pass.sample_cpu ? thread_cpu_seconds() : 0;
        double waited = 0, util = 0, vmax2 = 0;
        std::uint64_t broke_now = 0;
        const std::size_t r0 = ranges * tid / nt, r1 = ranges * (tid + 1) / nt;
        if (m.probe_.present())
            for (std::size_t r = r0; r < r1; ++r)
                m.probe_.forces_of(m.p_, sched.range[r] * SlotLayout::kChunk,
                                   sched.range[r + 1] * SlotLayout::kChunk);
        for (std::size_t r = r0; r < r1; ++r) {
            const SlotSchedule::CrossIn& in = sched.cross_in[r];
            if (!in.chunks.empty())
                bonds(pass, in.chunks.data(), in.chunks.size(), in.lanes.data(), true, sched.cross_f.data(),
                      Rotations ? sched.cross_t.data() : nullptr, in.entry.data(), broke_now, util);
            sched.done[r].step.store(pass.epoch, std::memory_order_release);
        }
        for (std::size_t r = r0; r < r1; ++r) {
            double* own = sched.own_f[r].data();
            double* own_t = Rotations ? sched.own_t[r].data() : nullptr;
            const std::size_t first = sched.range[r];
            for (const SlotSchedule::Block& blk : sched.blocks[r]) {
                if (blk.wait) {
                    for (std::uint32_t t : sched.wait_for[r])
                        waited += wait_for_flag(sched.done[t].step, pass.epoch);
                }
                const std::size_t at = (blk.bond_begin - first) % sched.ring * per_chunk;
                bonds(pass, pass_order_.data() + blk.bond_begin, blk.bond_end - blk.bond_begin,
                      pass.cross ? pass.cross + blk.bond_begin * S : nullptr, false, own + at,
                      Rotations ? own_t + at : nullptr, nullptr, broke_now, util);
                vmax2 = std::max(vmax2, sums(pass, blk.sum_begin, blk.sum_end, own, own_t));
            }
            // My spheres' forces are final now, but for the deferred ones'.
            for (std::uint32_t w : sched.reaction_windows[r])
                if (!reaction_deferred_[w]) m.sum_reaction_window(w);
        }
        busy_s_[tid] = omp_get_wtime() - start - waited;
        if (pass.sample_cpu) on_cpu_s_[tid] = thread_cpu_seconds() - start_cpu - waited;
        thread_out_[tid] = ThreadOut{broke_now, util, vmax2};
    }

    // The bonds of list entries; lanes by mask (indexed by list entry), owner forces as the AVX-512 sweeps.
    void bonds(Pass& pass, const std::uint32_t* list, std::size_t count, const std::uint8_t* mask, bool want,
               double* own, double* own_t, const std::uint32_t* own_entry, std::uint64_t& broke, double& u) {
        if constexpr (kSimdCapable) {
            if (simd_bonds_) {
                simd::BondSweepStats st;
                if constexpr (simd_law_of<Law> == SimdLaw::Brittle)
                    simd::brittle_bond_sweep(pass.ba, list, count, mask, want, own, own_t, own_entry, st);
                else if constexpr (simd_law_of<Law> == SimdLaw::BrittleMoments)
                    simd::brittle_moments_bond_sweep(pass.ba, list, count, mask, want, own, own_t, own_entry,
                                                     st);
                else
                    simd::elastoplastic_bond_sweep(pass.ba, list, count, mask, want, own, own_t, own_entry,
                                                   st);
                broke += st.broke;
                u = std::max(u, st.utilization_sq);
                return;
            }
        }
        pass.scalar_bonds.sweep(list, count, mask, want, own, own_t, own_entry, broke, u);
    }

    // The sums and integration of sum entries [b, e) of the plan.
    double sums(Pass& pass, std::size_t b, std::size_t e, const double* own, const double* own_t) {
        const std::uint32_t* list = pass.sched.sum_order.data() + b;
        const std::uint32_t* entry = pass.sched.sum_entry.data() + b;
        const std::uint32_t* back = pass.sched.sum_back.data() + b;
        if (simd_sum_) return simd::sum_and_integrate(pass.sa, list, e - b, own, own_t, entry, back);
        return pass.scalar_sums.sum_and_integrate(list, e - b, own, own_t, entry, back);
    }

    // Spheres in a candidate contact pair or under the probe: their forces are completed serially.
    void refresh_deferred(Model& m) {
        if (m.contacts_.rebuilds() == deferred_at_contact_rebuilds_ &&
            m.probe_.builds() == deferred_at_probe_builds_)
            return;
        deferred_at_contact_rebuilds_ = m.contacts_.rebuilds();
        deferred_at_probe_builds_ = m.probe_.builds();
        for (std::uint32_t i : deferred_spheres_) deferred_flag_[i] = 0;
        deferred_spheres_.clear();
        m.contacts_.collect_spheres(deferred_spheres_);
        std::sort(deferred_spheres_.begin(), deferred_spheres_.end());
        deferred_spheres_.erase(std::unique(deferred_spheres_.begin(), deferred_spheres_.end()),
                                deferred_spheres_.end());
        for (std::uint32_t i : deferred_spheres_) deferred_flag_[i] = 1;
        std::fill(reaction_deferred_.begin(), reaction_deferred_.end(), 0);
        for (std::uint32_t i : deferred_spheres_) reaction_deferred_[GroupReactionSums::window_of(i)] = 1;
        m.probe_.select_pass_spheres(m.p_, deferred_flag_);
    }

    void fill_simd_args(Model& m, simd::SlotBondArgs& ba, simd::SumIntegrateArgs& sa) {
        Particles& p = m.p_;
        ba.x = p.x.data();
        ba.y = p.y.data();
        ba.z = p.z.data();
        ba.vx = p.vx.data();
        ba.vy = p.vy.data();
        ba.vz = p.vz.data();
        ba.radius = p.radius.data();
        if constexpr (Rotations) {
            ba.wx = p.wx.data();
            ba.wy = p.wy.data();
            ba.wz = p.wz.data();
            sa.wx = p.wx.data();
            sa.wy = p.wy.data();
            sa.wz = p.wz.data();
            sa.tx = p.tx.data();
            sa.ty = p.ty.data();
            sa.tz = p.tz.data();
            sa.inv_inertia = p.inv_inertia.data();
        }
        ba.uniform_radius = uniform_radius_;
        ba.avoid_granular_ratcheting = m.avoid_ratcheting_;
        ba.n = p.size();
        ba.owned_slots = layout_.owned_slots;
        ba.partner = layout_.partner.data();
        ba.constants = constants_.data();
        ba.uniform_constants = stride_ == 0;
        if constexpr (kSimdCapable) {
            ba.shear = states_.shear.data();
            ba.status = states_.status.data();
            if constexpr (simd_law_of<Law> == SimdLaw::Elastoplastic) ba.plastic = states_.plastic.data();
            if constexpr (simd_law_of<Law> == SimdLaw::BrittleMoments) ba.moment = states_.moment.data();
        }
        ba.dt = m.integ_.dt;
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
        sa.group = group_padded_.data();
        sa.deferred = deferred_flag_.data();
        sa.group_velocity = m.group_velocity_.data();
        sa.n = p.size();
        sa.owned_slots = layout_.owned_slots;
        sa.back_slots = layout_.back_slots;
        sa.back_lanes = layout_.back_lanes.data();
        sa.dt = m.integ_.dt;
        sa.local_damping = m.integ_.local_damping;
        sa.viscous_damping_per_s = m.integ_.viscous_damping_per_s;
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
};

}  // namespace gmdem
