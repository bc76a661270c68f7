// ThreadBalance (engine/core/thread_balance.hpp): the threads' shares of the slot kernels' pass follow the
// speeds their busy times show, and stay put while the threads finish together.
#include "engine/core/thread_balance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace gmdem {
namespace {

// Busy seconds of one step when thread t does shares[t] of a 1-second job at speed[t].
std::vector<double> busy(const ThreadBalance& b, const std::vector<double>& speed) {
    std::vector<double> s(speed.size());
    for (std::size_t t = 0; t < speed.size(); ++t) s[t] = b.shares()[t] / speed[t];
    return s;
}

// Feeds steps of threads at the given speeds until a window closes; true when the shares changed.
bool one_window(ThreadBalance& b, const std::vector<double>& speed) {
    for (std::size_t i = 0; i < b.window_steps(); ++i) {
        const std::vector<double> s = busy(b, speed);
        if (b.observe(s.data(), s.data(), s.size(), 1.0)) return true;
    }
    return false;
}

// kPersistWindows windows at the same speeds; true when the shares changed at the last.
bool run_window(ThreadBalance& b, const std::vector<double>& speed) {
    for (std::size_t w = 1; w < ThreadBalance::kPersistWindows; ++w)
        if (one_window(b, speed)) return true;
    return one_window(b, speed);
}

TEST(ThreadBalance, StartsFromEqualShares) {
    ThreadBalance b;
    b.reset(2);
    ASSERT_EQ(b.threads(), 2u);
    EXPECT_DOUBLE_EQ(b.shares()[0], 0.5);
    EXPECT_DOUBLE_EQ(b.shares()[1], 0.5);
}

// Windows at the given speeds until the shares stop moving (at most `limit` rebalances); the rebalances made.
std::size_t settle(ThreadBalance& b, const std::vector<double>& speed, std::size_t limit = 20) {
    std::size_t moves = 0;
    while (moves < limit && run_window(b, speed)) ++moves;
    return moves;
}

TEST(ThreadBalance, GivesASlowerCoreAShareInProportionToItsSpeed) {
    ThreadBalance b;
    b.reset(2);
    // Thread 1 runs at half the speed of thread 0: the balanced cut is 2/3 and 1/3 (equal busy times). Each
    // rebalance goes half way, so the first lands at 0.5 + (2/3 - 0.5) / 2.
    EXPECT_TRUE(run_window(b, {1.0, 0.5}));
    EXPECT_NEAR(b.shares()[0], 0.5 + 0.5 * (2.0 / 3.0 - 0.5), 1e-12);
    const std::size_t moves = settle(b, {1.0, 0.5});
    EXPECT_LT(moves, 20u) << "must settle";
    // Settled: the busy times within kTolerance of their mean, shares within a few % of the speeds' 2/3.
    const double busy0 = b.shares()[0] / 1.0, busy1 = b.shares()[1] / 0.5;
    EXPECT_LE(std::max(busy0, busy1), (1 + ThreadBalance::kTolerance) * 0.5 * (busy0 + busy1));
    EXPECT_NEAR(b.shares()[0], 2.0 / 3.0, 0.03);
    EXPECT_NEAR(b.shares()[0] + b.shares()[1], 1.0, 1e-12);
    // The cores swap speeds: the shares follow.
    settle(b, {0.5, 1.0});
    EXPECT_NEAR(b.shares()[0], 1.0 / 3.0, 0.03);
}

TEST(ThreadBalance, IgnoresWindowsInWhichAThreadLostItsCoreToAnotherProcess) {
    ThreadBalance b;
    b.reset(2);
    // Thread 1 takes twice as long, but held its core only 60 % of that time: time slices lost to another
    // process, not a slower core. No window counts.
    for (int w = 0; w < 10; ++w)
        for (std::size_t i = 0; i < b.window_steps(); ++i) {
            const double busy[2] = {0.5, 1.0}, on_cpu[2] = {0.5, 0.6};
            EXPECT_FALSE(b.observe(busy, on_cpu, 2, 1.0));
        }
    EXPECT_EQ(b.rebalances(), 0u);
    EXPECT_DOUBLE_EQ(b.shares()[0], 0.5);
    // Nor does a window in which no step read the CPU clock.
    for (int w = 0; w < 10; ++w)
        for (std::size_t i = 0; i < b.window_steps(); ++i) {
            const double busy[2] = {0.5, 1.0};
            EXPECT_FALSE(b.observe(busy, nullptr, 2, 1.0));
        }
    EXPECT_EQ(b.rebalances(), 0u);
}

TEST(ThreadBalance, JudgesTheCoresFromTheStepsThatReadTheCpuClock) {
    ThreadBalance b;
    b.reset(2);
    // Thread 1 at half speed; one step in kCpuSampleSteps reads the CPU clock (on its core all the time).
    for (int w = 0; w < 2; ++w)
        for (std::size_t i = 0; i < b.window_steps(); ++i) {
            const double busy[2] = {b.shares()[0], b.shares()[1] / 0.5};
            const bool moved =
                b.observe(busy, i % ThreadBalance::kCpuSampleSteps == 0 ? busy : nullptr, 2, 1.0);
            EXPECT_EQ(moved, w == 1 && i + 1 == b.window_steps());
        }
    EXPECT_GT(b.shares()[0], 0.5);
}

TEST(ThreadBalance, WaitsForTheSameThreadToBeSlowestWindowAfterWindow) {
    ThreadBalance b;
    b.reset(2);
    // One window with thread 1 at half speed is not enough; nor is the slowness moving between the threads.
    EXPECT_FALSE(one_window(b, {1.0, 0.5}));
    for (int i = 0; i < 5; ++i)
        EXPECT_FALSE(
            one_window(b, i % 2 == 0 ? std::vector<double>{0.5, 1.0} : std::vector<double>{1.0, 0.5}));
    EXPECT_DOUBLE_EQ(b.shares()[0], 0.5);
    EXPECT_EQ(b.rebalances(), 0u);
    // The same thread slowest in consecutive windows: the shares move.
    EXPECT_FALSE(one_window(b, {1.0, 0.5}));
    EXPECT_TRUE(one_window(b, {1.0, 0.5}));
}

TEST(ThreadBalance, IgnoresImbalanceWithinItsTolerance) {
    ThreadBalance b;
    b.reset(2);
    // 3 % apart: the slowest busy time is 1.5 % above the mean, under kTolerance.
    EXPECT_FALSE(run_window(b, {1.0, 0.97}));
    EXPECT_DOUBLE_EQ(b.shares()[0], 0.5);
}

TEST(ThreadBalance, NeverWritesAThreadOff) {
    ThreadBalance b;
    b.reset(2);
    // A thread 1000 times slower, window after window, keeps a quarter of an equal share.
    settle(b, {1.0, 0.001});
    EXPECT_GT(b.shares()[1], 0.25 * 0.5 * 0.99);
    EXPECT_NEAR(b.shares()[0] + b.shares()[1], 1.0, 1e-12);
}

TEST(ThreadBalance, FixedSharesNeverMove) {
    ThreadBalance b;
    b.reset(2, {1.0, 3.0});
    EXPECT_DOUBLE_EQ(b.shares()[0], 0.25);
    EXPECT_DOUBLE_EQ(b.shares()[1], 0.75);
    EXPECT_FALSE(run_window(b, {1.0, 0.1}));
    EXPECT_DOUBLE_EQ(b.shares()[1], 0.75);
}

TEST(ThreadBalance, OneThreadHasNothingToBalance) {
    ThreadBalance b;
    b.reset(1);
    const double s = 1.0;
    for (int i = 0; i < 100; ++i) EXPECT_FALSE(b.observe(&s, &s, 1, 1.0));
}

TEST(ThreadBalance, LengthensItsWindowWhenRebuildsAreCostly) {
    ThreadBalance b;
    b.reset(2);
    ASSERT_TRUE(run_window(b, {1.0, 0.5}));  // steps of 1 s
    b.rebuilt(10.0);                         // a 10 s rebuild: at most 2 % of the steps between rebuilds
    EXPECT_EQ(b.window_steps(), 500u);
    b.rebuilt(1e-6);
    EXPECT_EQ(b.window_steps(), ThreadBalance::kMinWindowSteps);
}

}  // namespace
}  // namespace gmdem
