// run_sweep with SweepHooks::parallelism: at most N children run at once (and N do), the table keeps the
// sweep's order whatever order children end in, a failing child fails alone, a cancelled child stops the
// sweep (no child starts after it, the exception comes back), the hook sees every child once.
#include "engine/analysis/sweep.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <thread>

#include "engine/io/job_runner.hpp"

namespace {

using namespace gmdem::analysis;
using nlohmann::json;

json spec_of(int n) {
    json values = json::array();
    for (int i = 1; i <= n; ++i) values.push_back(i);
    return {{"kind", "sweep"},
            {"base", {{"kind", "tensile"}, {"label", "fake"}}},
            {"grid", {{"loading.case", values}}}};
}

int case_of(const json& job) {
    return job["loading"]["case"].get<int>();
}

// A runner that sleeps (later cases shorter, so they end out of order) and counts children running at once.
struct CountingRunner {
    std::atomic<int> now{0}, most{0};
    std::mutex mutex;
    std::vector<int> started;
    ChildRunner runner(int cases, int fail_case = 0, int cancel_case = 0) {
        return [this, cases, fail_case, cancel_case](const json& job, const std::string&) -> json {
            const int c = case_of(job);
            {
                std::lock_guard lock(mutex);
                started.push_back(c);
            }
            const int running = ++now;
            int seen = most.load();
            while (running > seen && !most.compare_exchange_weak(seen, running)) {
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(10 * (cases + 1 - c)));
            --now;
            if (c == fail_case) throw gmdem::io::JobError("case " + std::to_string(c) + " failed");
            if (c == cancel_case) throw gmdem::io::JobCancelled();
            return {{"peak_force_N", 10.0 * c}};
        };
    }
};

}  // namespace

TEST(SweepParallel, AtMostNAtOnceAndTheTableKeepsTheSweepOrder) {
    CountingRunner r;
    SweepHooks hooks;
    hooks.parallelism = 3;
    std::vector<std::size_t> done_counts;
    hooks.on_child_done = [&](std::size_t done, std::size_t all, const SweepChild&,
                              const SweepChildOutcome&) {
        EXPECT_EQ(all, 7u);
        done_counts.push_back(done);  // one call at a time: no lock needed here
    };
    const json result = run_sweep(spec_of(7), {}, r.runner(7, /*fail_case=*/4), hooks);
    EXPECT_EQ(r.most.load(), 3);
    EXPECT_EQ(done_counts, (std::vector<std::size_t>{1, 2, 3, 4, 5, 6, 7}));
    EXPECT_EQ(result["succeeded"], 6);
    EXPECT_EQ(result["failed"], 1);
    const json& rows = result["table"]["rows"];
    ASSERT_EQ(rows.size(), 7u);
    for (int i = 0; i < 7; ++i) {
        EXPECT_EQ(rows[i][0], i + 1);  // the override column, in the sweep's order
        EXPECT_EQ(result["children"][i]["index"], i);
        if (i + 1 == 4) {
            EXPECT_EQ(result["children"][i]["status"], "failed");
            EXPECT_EQ(result["children"][i]["error"], "case 4 failed");
        } else {
            EXPECT_EQ(result["children"][i]["summary"]["peak_force_N"], 10.0 * (i + 1));
        }
    }
}

TEST(SweepParallel, OneAtATimeByDefault) {
    CountingRunner r;
    const json result = run_sweep(spec_of(4), {}, r.runner(4));
    EXPECT_EQ(r.most.load(), 1);
    EXPECT_EQ(r.started, (std::vector<int>{1, 2, 3, 4}));
    EXPECT_EQ(result["succeeded"], 4);
}

TEST(SweepParallel, ACancelledChildStopsTheSweep) {
    CountingRunner r;
    SweepHooks hooks;
    hooks.parallelism = 2;
    EXPECT_THROW(run_sweep(spec_of(8), {}, r.runner(8, 0, /*cancel_case=*/2), hooks),
                 gmdem::io::JobCancelled);
    // Cases 1 and 2 start together; 2 is cancelled before 1 ends, so at most one more child (taken by the
    // thread that ran 1) may have started, never the rest.
    EXPECT_LE(r.started.size(), 3u);
    EXPECT_EQ(r.now.load(), 0);  // every started child was waited for
}
