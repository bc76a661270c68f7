// StepTeam (engine/core/step_team.hpp): run(fn) calls fn(t) exactly once on every thread t of the team, t = 0
// on the caller, and returns only when every call has returned; workers that fell asleep between runs wake.
#include "engine/core/step_team.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <set>
#include <thread>
#include <vector>

namespace gmdem {
namespace {

TEST(StepTeam, EveryThreadRunsOnceAndRunReturnsAfterAll) {
    for (std::size_t threads : {1u, 2u, 3u}) {
        StepTeam team(threads);
        ASSERT_EQ(team.threads(), threads);
        std::vector<std::uint64_t> calls(threads, 0);
        std::vector<std::thread::id> ids(threads);
        const int runs = 5000;
        for (int r = 0; r < runs; ++r) {
            auto fn = [&](std::size_t t) {
                ++calls[t];  // each slot written by its thread only: a data race if two threads ran one t
                ids[t] = std::this_thread::get_id();
            };
            team.run(fn);
            // run() returned: every call of this run is complete and visible here.
            for (std::size_t t = 0; t < threads; ++t) ASSERT_EQ(calls[t], static_cast<std::uint64_t>(r + 1));
        }
        EXPECT_EQ(ids[0], std::this_thread::get_id()) << "thread 0 is the caller";
        EXPECT_EQ(std::set<std::thread::id>(ids.begin(), ids.end()).size(), threads) << "one thread per t";
    }
}

TEST(StepTeam, WorkersRunConcurrentlyWithTheCaller) {
    // Thread 0 waits for thread 1's flag: a team that ran the calls one after another would never return.
    StepTeam team(2);
    std::atomic<int> flag{0};
    auto fn = [&](std::size_t t) {
        if (t == 1)
            flag.store(1, std::memory_order_release);
        else
            while (flag.load(std::memory_order_acquire) == 0) std::this_thread::yield();
    };
    team.run(fn);
    EXPECT_EQ(flag.load(), 1);
}

TEST(StepTeam, WorkersAsleepAfterALongPauseWakeForTheNextRun) {
    StepTeam team(2);
    std::atomic<int> sum{0};
    auto fn = [&](std::size_t t) { sum.fetch_add(static_cast<int>(t) + 1); };
    team.run(fn);
    // Longer than the spin and yield phases: the worker sleeps on the futex.
    const auto pause = std::chrono::duration<double>(3 * StepTeam::kYieldSeconds);
    for (int r = 0; r < 3; ++r) {
        std::this_thread::sleep_for(pause);
        team.run(fn);
    }
    EXPECT_EQ(sum.load(), 4 * 3);
}

TEST(StepTeam, DestroyingAnIdleOrSleepingTeamJoinsItsWorkers) {
    for (bool sleep_first : {false, true}) {
        auto team = std::make_unique<StepTeam>(3);
        int ran = 0;
        auto fn = [&](std::size_t t) {
            if (t == 0) ++ran;
        };
        team->run(fn);
        if (sleep_first)
            std::this_thread::sleep_for(std::chrono::duration<double>(3 * StepTeam::kYieldSeconds));
        team.reset();  // returns only once the workers have exited
        EXPECT_EQ(ran, 1);
    }
}

}  // namespace
}  // namespace gmdem
