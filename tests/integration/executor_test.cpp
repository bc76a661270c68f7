// The local pool executor with fake job kinds: runs, cancel of a running job, shutdown requeues.
#include <gtest/gtest.h>

#include "server/jobs/local_pool_executor.hpp"
#include "test_app.hpp"

using namespace gmdem::server;
using gmdem::test::TestApp;
using nlohmann::json;

namespace {
// Runs until cancelled (checks the flag like the engine does between steps).
RunOutcome until_cancelled(const json&, const RunContext& ctx) {
    for (int i = 0; i < 3000; ++i) {
        if (ctx.cancel && *ctx.cancel) throw gmdem::io::JobCancelled();
        if (ctx.on_progress) ctx.on_progress({i / 3000.0, static_cast<std::uint64_t>(i), "spinning"});
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    throw gmdem::io::JobError("never cancelled");
}

template <class F>
bool wait_for(F f, std::chrono::milliseconds limit = std::chrono::milliseconds(5000)) {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end) {
        if (f()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return f();
}

std::string submit(TestApp& app) {
    auto r = app.call("POST", "/v1/jobs", gmdem::test::example_job("tensile-small").dump());
    return json::parse(r.body).at("id").get<std::string>();
}
}  // namespace

TEST(Executor, RunsQueuedJobs) {
    TestApp app;
    auto lifecycle = app.lifecycle();
    LocalPoolExecutor pool(lifecycle, 2, std::chrono::milliseconds(50));
    app.context.executor = &pool;
    pool.start();
    std::vector<std::string> ids;
    for (int i = 0; i < 6; ++i) ids.push_back(submit(app));
    for (const auto& id : ids)
        EXPECT_TRUE(wait_for([&] { return app.store.get_job(id)->status == "succeeded"; })) << id;
    EXPECT_TRUE(pool.shutdown(std::chrono::steady_clock::now() + std::chrono::seconds(5)));
}

TEST(Executor, CancelRunningStopsWithinASecond) {
    TestApp app;
    app.kinds.add({"tensile", "job-tensile", "slow", until_cancelled});
    auto lifecycle = app.lifecycle();
    LocalPoolExecutor pool(lifecycle, 1, std::chrono::milliseconds(50));
    app.context.executor = &pool;
    pool.start();
    const auto id = submit(app);
    ASSERT_TRUE(wait_for([&] { return app.store.get_job(id)->status == "running"; }));
    const auto t0 = std::chrono::steady_clock::now();
    auto r = app.call("POST", "/v1/jobs/" + id + ":cancel");
    EXPECT_EQ(r.status, 202) << r.body;
    EXPECT_TRUE(wait_for([&] { return app.store.get_job(id)->status == "cancelled"; },
                         std::chrono::milliseconds(1000)));
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));
    pool.shutdown(std::chrono::steady_clock::now() + std::chrono::seconds(5));
}

TEST(Executor, ShutdownRequeuesWithoutUsingAnAttempt) {
    TestApp app;
    app.kinds.add({"tensile", "job-tensile", "slow", until_cancelled});
    auto lifecycle = app.lifecycle();
    LocalPoolExecutor pool(lifecycle, 1, std::chrono::milliseconds(50));
    pool.start();
    const auto id = submit(app);
    pool.wake();
    ASSERT_TRUE(wait_for([&] { return app.store.get_job(id)->status == "running"; }));
    EXPECT_TRUE(pool.shutdown(std::chrono::steady_clock::now() + std::chrono::seconds(5)));
    auto job = app.store.get_job(id);
    EXPECT_EQ(job->status, "queued");
    EXPECT_EQ(job->attempts, 0);
}
