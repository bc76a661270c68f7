// The real gmdemd through crashes and signals, and under concurrent clients.
#include <gtest/gtest.h>

#include <mutex>

#include "daemon_process.hpp"
#include "test_app.hpp"

using namespace gmdem::test;
using nlohmann::json;

namespace {
json tensile_at(double speed_mm_s, const std::string& label) {
    json j = example_job("tensile-small");
    j["loading"]["numerical_speed_mm_s"] = speed_mm_s;
    j["label"] = label;
    return j;
}
}  // namespace

TEST(DaemonLifecycle, TwoHundredJobsFromEightClientsPersistExactlyOnce) {
    auto dir = temp_dir("gmdem-concurrent");
    Daemon d(dir, {"--workers", "0", "--io-threads", "4"});
    d.start();
    ASSERT_TRUE(d.wait_healthy());
    std::mutex mutex;
    std::set<std::string> ids;
    std::atomic<int> created{0};
    std::vector<std::thread> clients;
    for (int t = 0; t < 8; ++t)
        clients.emplace_back([&, t] {
            auto c = d.client();
            for (int i = 0; i < 25; ++i) {
                const std::string label = "c" + std::to_string(t) + "-" + std::to_string(i);
                auto r = c.request("POST", "/v1/jobs", tensile_at(500, label).dump(),
                                   {{"Idempotency-Key", label}});
                if (r.status == 201) ++created;
                std::lock_guard lock(mutex);
                ids.insert(r.json().value("id", ""));
            }
        });
    for (auto& t : clients) t.join();
    EXPECT_EQ(created.load(), 200);
    EXPECT_EQ(ids.size(), 200u);
    // Restart: what was answered 201 is in the file.
    d.signal(SIGTERM);
    ASSERT_EQ(d.wait_exit(std::chrono::seconds(10)), 0);
    Daemon again(dir, {"--workers", "0"});
    again.start();
    ASSERT_TRUE(again.wait_healthy());
    std::set<std::string> labels, listed;
    std::string token;
    int pages = 0;
    do {
        auto page =
            again.client()
                .request("GET", "/v1/jobs?page_size=64" + (token.empty() ? "" : "&page_token=" + token))
                .json();
        for (const auto& j : page["jobs"]) {
            listed.insert(j["id"].get<std::string>());
            labels.insert(j["label"].get<std::string>());
        }
        token = page["next_page_token"].is_null() ? "" : page["next_page_token"].get<std::string>();
    } while (!token.empty() && ++pages < 20);
    EXPECT_EQ(listed, ids);
    EXPECT_EQ(labels.size(), 200u);
    again.signal(SIGTERM);
    again.wait_exit(std::chrono::seconds(10));
    std::filesystem::remove_all(dir);
}

TEST(DaemonLifecycle, KillNineWhileRunningThenRestartCompletes) {
    auto dir = temp_dir("gmdem-kill");
    std::string id;
    {
        Daemon d(dir, {"--workers", "1"});
        d.start();
        ASSERT_TRUE(d.wait_healthy());
        id = d.client().request("POST", "/v1/jobs", tensile_at(100, "crash").dump()).json()["id"];
        ASSERT_EQ(wait_status(d.client(), id, "running", std::chrono::seconds(30))["status"], "running");
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        d.signal(SIGKILL);
        EXPECT_EQ(d.wait_exit(std::chrono::seconds(5)), 128 + SIGKILL);
    }
    Daemon d(dir, {"--workers", "1"});
    d.start();
    ASSERT_TRUE(d.wait_healthy());
    auto job = wait_status(d.client(), id, "succeeded,failed", std::chrono::seconds(150));
    EXPECT_EQ(job["status"], "succeeded") << job.dump();
    EXPECT_EQ(job["attempts"], 1);  // the run the crash cut short gave its attempt back
    EXPECT_EQ(job["interruptions"], 1);
    d.signal(SIGTERM);
    EXPECT_EQ(d.wait_exit(std::chrono::seconds(10)), 0);
    std::filesystem::remove_all(dir);
}

TEST(DaemonLifecycle, SigtermDrainsAndLeavesTheRunningJobQueued) {
    auto dir = temp_dir("gmdem-term");
    std::string id;
    {
        Daemon d(dir, {"--workers", "1"});
        d.start();
        ASSERT_TRUE(d.wait_healthy());
        id = d.client().request("POST", "/v1/jobs", tensile_at(5, "drain").dump()).json()["id"];
        ASSERT_EQ(wait_status(d.client(), id, "running", std::chrono::seconds(30))["status"], "running");
        const auto t0 = std::chrono::steady_clock::now();
        d.signal(SIGTERM);
        EXPECT_EQ(d.wait_exit(std::chrono::seconds(10)), 0);
        EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
    }
    Daemon d(dir, {"--workers", "0"});
    d.start();
    ASSERT_TRUE(d.wait_healthy());
    auto job = d.client().request("GET", "/v1/jobs/" + id).json();
    EXPECT_EQ(job["status"], "queued");
    EXPECT_EQ(job["attempts"], 0);
    d.signal(SIGTERM);
    EXPECT_EQ(d.wait_exit(std::chrono::seconds(10)), 0);
    std::filesystem::remove_all(dir);
}
