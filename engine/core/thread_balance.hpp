#pragma once
// Work shares of the threads of the slot kernels' pass (slot_kernel.hpp). The pass is cut into
// one range of spheres per thread, each of a share of the step's work (a cost model of bonds and sums); on
// a shared virtual machine the cores can run at different speeds that change for minutes, and an equal cut
// leaves the faster thread waiting for the slower one at the end of every step. ThreadBalance adds up each
// thread's busy time (wall time computing, not waiting) over windows of steps; when the same thread is the
// slowest, by more than kTolerance over the mean, in kPersistWindows windows in a row, it moves the shares
// half way to the measured speeds (share / busy time). A window in which a thread held its core for less than
// kOnCoreFraction of its busy time (CPU time: another process took time slices from it) does not count: such
// a thread is slow in whole slices that no cut predicts, and moving work off it measured slower. Which thread
// computes a bond or a sum never changes a number (tests/unit/kernel_equivalence_test.cpp), so the cut is
// free to follow the machine. Fixed shares (SimulationOptions::thread_shares) turn the adaptation off.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace gmdem {

class ThreadBalance {
  public:
    static constexpr std::size_t kMinWindowSteps = 32;  // steps per measurement, at least
    static constexpr double kTolerance = 0.04;         // slowest thread's busy time above the mean [fraction]
    static constexpr double kRebuildBudget = 0.02;     // rebuilds' time per step time, at most [fraction]
    static constexpr std::size_t kPersistWindows = 2;  // windows in a row with the same thread slowest
    static constexpr std::size_t kCpuSampleSteps = 8;  // steps per CPU-time reading (the caller's)
    static constexpr double kOnCoreFraction = 0.95;    // CPU time per busy time of a window that counts
    static constexpr double kStepFraction = 0.5;       // of the way to the measured speeds' shares

    // Equal shares for `threads` threads, adaptive; or the given shares (normalised), fixed.
    void reset(std::size_t threads, const std::vector<double>& fixed_shares = {}) {
        fixed_ = !fixed_shares.empty();
        shares_.assign(threads, 1.0 / static_cast<double>(std::max<std::size_t>(threads, 1)));
        if (fixed_) {
            double total = 0;
            for (std::size_t t = 0; t < threads; ++t) total += t < fixed_shares.size() ? fixed_shares[t] : 0;
            if (total > 0)
                for (std::size_t t = 0; t < threads; ++t)
                    shares_[t] = (t < fixed_shares.size() ? fixed_shares[t] : 0) / total;
        }
        busy_s_.assign(threads, 0);
        on_cpu_s_.assign(threads, 0);
        sampled_busy_s_.assign(threads, 0);
        steps_ = 0;
        step_s_ = 0;
    }

    const std::vector<double>& shares() const { return shares_; }
    std::size_t threads() const { return shares_.size(); }
    std::size_t rebalances() const { return rebalances_; }

    // One step's busy seconds per thread (wall time computing, not waiting for another thread), the part of
    // them each thread held its core (its CPU time; nullptr on the steps that did not read it: a CPU clock
    // read is a system call, so the caller reads it every kCpuSampleSteps steps), and the
    // wall time of the step's parallel pass (the rebuild budget's measure of a step). True when the shares
    // changed: the caller rebuilds its schedule, and reports the rebuild's time.
    bool observe(const double* busy_s, const double* on_cpu_s, std::size_t threads, double step_wall_s) {
        if (fixed_ || threads != shares_.size() || threads < 2) return false;
        for (std::size_t t = 0; t < threads; ++t) {
            busy_s_[t] += busy_s[t];
            if (on_cpu_s) {
                sampled_busy_s_[t] += busy_s[t];
                on_cpu_s_[t] += on_cpu_s[t];
            }
        }
        step_s_ += step_wall_s;
        if (++steps_ < window_steps_) return false;
        double mean = 0, slowest = 0;
        for (double b : busy_s_) {
            mean += b / static_cast<double>(threads);
            slowest = std::max(slowest, b);
        }
        const double mean_step_s = step_s_ / static_cast<double>(steps_);
        const bool measured = std::all_of(busy_s_.begin(), busy_s_.end(), [](double b) { return b > 0; });
        const std::size_t slow_thread =
            static_cast<std::size_t>(std::max_element(busy_s_.begin(), busy_s_.end()) - busy_s_.begin());
        // A thread that shared its core with another process (CPU time well under its busy time) was slow
        // for want of the core, in whole time slices that no cut can predict: such a window says nothing.
        bool on_core = true;  // and a window without a CPU-time sample does not count either
        for (std::size_t t = 0; t < threads; ++t)
            on_core =
                on_core && sampled_busy_s_[t] > 0 && on_cpu_s_[t] >= kOnCoreFraction * sampled_busy_s_[t];
        const bool uneven = measured && on_core && slowest > mean * (1 + kTolerance);
        // A core that is slower for minutes is slower window after window; one that lost a time slice or two
        // to another process is not (and no cut helps it): act on kPersistWindows windows in a row with the
        // same thread slowest.
        streak_ = !uneven ? 0 : (streak_ > 0 && slow_thread == streak_thread_) ? streak_ + 1 : 1;
        streak_thread_ = slow_thread;
        const bool act = streak_ >= kPersistWindows;
        if (act) {
            streak_ = 0;
            // Speed of thread t: its share done per busy second; new shares in proportion, each at least a
            // quarter of an equal share (a thread that was descheduled for a while is not written off).
            std::vector<double> speed(threads), target(threads);
            for (std::size_t t = 0; t < threads; ++t) speed[t] = shares_[t] / busy_s_[t];
            const double floor = 0.25 / static_cast<double>(threads);
            std::vector<bool> pinned(threads, false);  // held at the floor; the others share the rest
            for (bool changed = true; changed;) {
                changed = false;
                double free_speed = 0, rest = 1;
                for (std::size_t t = 0; t < threads; ++t) {
                    if (pinned[t])
                        rest -= floor;
                    else
                        free_speed += speed[t];
                }
                for (std::size_t t = 0; t < threads; ++t) {
                    target[t] = pinned[t] ? floor : rest * speed[t] / free_speed;
                    if (!pinned[t] && target[t] < floor) pinned[t] = changed = true;
                }
            }
            // Half way there: a speed difference that lasts is closed within a few rebalances, a misread
            // window moves the cut by half its error.
            for (std::size_t t = 0; t < threads; ++t) shares_[t] += kStepFraction * (target[t] - shares_[t]);
            ++rebalances_;
        }
        std::fill(busy_s_.begin(), busy_s_.end(), 0.0);
        std::fill(on_cpu_s_.begin(), on_cpu_s_.end(), 0.0);
        std::fill(sampled_busy_s_.begin(), sampled_busy_s_.end(), 0.0);
        steps_ = 0;
        step_s_ = 0;
        last_step_s_ = mean_step_s;
        return act;
    }

    // The time the caller took to rebuild after a change: the window grows so that rebuilds cost at most
    // kRebuildBudget of the steps between them.
    void rebuilt(double rebuild_s) {
        if (last_step_s_ <= 0) return;
        const double steps = std::ceil(rebuild_s / (kRebuildBudget * last_step_s_));
        window_steps_ =
            std::max<std::size_t>(kMinWindowSteps, static_cast<std::size_t>(std::min(steps, 1e6)));
    }
    std::size_t window_steps() const { return window_steps_; }

  private:
    std::vector<double> shares_, busy_s_, on_cpu_s_, sampled_busy_s_;
    std::size_t steps_ = 0, window_steps_ = kMinWindowSteps, rebalances_ = 0, streak_ = 0, streak_thread_ = 0;
    double step_s_ = 0, last_step_s_ = 0;
    bool fixed_ = false;
};

}  // namespace gmdem
