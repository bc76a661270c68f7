// Sweep children as ordinary jobs through the real gmdemd: rows of the jobs table with parent_id, listed by
// GET /v1/jobs?parent_id=, running in parallel up to the worker count; one worker does not deadlock;
// cancelling the parent cancels its children; a child that fails at run time fails alone; after kill -9 and a
// restart the children that had finished are reused, not run again.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <set>

#include "daemon_process.hpp"
#include "test_app.hpp"

using namespace gmdem::test;
using nlohmann::json;

namespace {

const char* kE = "parameters.overrides.particle_modulus_Pa";

// tensile-small shrunk to a 1.5 x 6 mm strip pulled to 10 %: ~0.05 s at the example's 2000 mm/s.
json tiny_base(double speed_mm_s = 2000) {
    json base = example_job("sweep-small")["base"];
    base["specimen"]["width_mm"] = 1.5;
    base["specimen"]["length_mm"] = 6;
    base["loading"]["max_strain"] = 0.1;
    base["loading"]["numerical_speed_mm_s"] = speed_mm_s;
    return base;
}

json sweep_of(const json& base, const json& overrides, const std::string& label) {
    return {{"kind", "sweep"}, {"label", label}, {"base", base}, {"overrides", overrides}};
}

std::string submit(const HttpClient& c, const json& job) {
    auto r = c.request("POST", "/v1/jobs", job.dump());
    EXPECT_EQ(r.status, 201) << r.body;
    return r.json().value("id", "");
}

json children_of(const HttpClient& c, const std::string& parent) {
    auto r = c.request("GET", "/v1/jobs?parent_id=" + parent + "&page_size=100");
    EXPECT_EQ(r.status, 200) << r.body;
    json jobs = r.json()["jobs"];
    std::sort(jobs.begin(), jobs.end(),
              [](const json& a, const json& b) { return a["created_at"] < b["created_at"]; });
    return jobs;
}

std::size_t column(const json& table, const std::string& name) {
    const auto& cols = table["columns"];
    for (std::size_t k = 0; k < cols.size(); ++k)
        if (cols[k] == name) return k;
    ADD_FAILURE() << "no column " << name << " in " << cols.dump();
    return 0;
}

// Waits until `parent` has at least `n` children in one of the statuses `want` (comma-separated).
json wait_children(const HttpClient& c, const std::string& parent, std::size_t n, const std::string& want,
                   std::chrono::seconds limit = std::chrono::seconds(60)) {
    const auto end = std::chrono::steady_clock::now() + limit;
    json kids;
    while (std::chrono::steady_clock::now() < end) {
        kids = children_of(c, parent);
        std::size_t k = 0;
        for (const auto& j : kids)
            if (("," + want + ",").find("," + j["status"].get<std::string>() + ",") != std::string::npos) ++k;
        if (k >= n) return kids;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return kids;
}

}  // namespace

TEST(DaemonChildJobs, SweepOnTwoWorkersRunsFourChildJobsInParallel) {
    DaemonFixture f({"--workers", "2"}, "gmdem-children-parallel");
    auto c = f.daemon.client();
    // 200 mm/s: each child takes about half a second, long enough for two to overlap.
    const std::string id = submit(
        c,
        sweep_of(tiny_base(200), {{{kE, 1.5e9}}, {{kE, 3e9}}, {{kE, 4.5e9}}, {{kE, 6e9}}}, "four children"));
    const json parent = wait_status(c, id, "succeeded,failed", std::chrono::seconds(120));
    ASSERT_EQ(parent["status"], "succeeded") << parent.dump();
    EXPECT_DOUBLE_EQ(parent["progress"]["fraction"].get<double>(), 1.0);
    EXPECT_EQ(parent["progress"]["message"], "4/4 children done, 0 running") << parent["progress"].dump();

    const json kids = children_of(c, id);
    ASSERT_EQ(kids.size(), 4u) << kids.dump();
    std::set<std::string> kid_ids;
    for (const auto& k : kids) {
        EXPECT_EQ(k["parent_id"], id);
        EXPECT_EQ(k["kind"], "tensile");
        EXPECT_EQ(k["status"], "succeeded");
        EXPECT_EQ(k["attempts"], 1);
        kid_ids.insert(k["id"].get<std::string>());
        // Each child is a job of its own: result, curve, HDF5 artifact.
        const std::string kid = k["id"];
        EXPECT_EQ(c.request("GET", "/v1/jobs/" + kid + "/result").status, 200);
        EXPECT_EQ(c.request("GET", "/v1/jobs/" + kid + "/curve").status, 200);
        EXPECT_NE(c.request("GET", "/v1/jobs/" + kid + "/artifacts").body.find("result.h5"),
                  std::string::npos);
        EXPECT_EQ(c.request("GET", "/v1/jobs/" + kid).json()["parent_id"], id);
    }
    // The table links every row to its child job, in the sweep's order.
    const json table = c.request("GET", "/v1/jobs/" + id + "/curve").json();
    ASSERT_EQ(table["rows"].size(), 4u);
    const std::size_t jid = column(table, "job_id"), e = column(table, kE), status = column(table, "status");
    for (std::size_t i = 0; i < 4; ++i) {
        EXPECT_EQ(table["rows"][i][status], "succeeded");
        EXPECT_TRUE(kid_ids.count(table["rows"][i][jid].get<std::string>())) << table["rows"][i].dump();
        const json child = c.request("GET", "/v1/jobs/" + table["rows"][i][jid].get<std::string>()).json();
        EXPECT_DOUBLE_EQ(child["parameters"]["resolved"]["particle_modulus_Pa"].get<double>(),
                         table["rows"][i][e].get<double>());
    }
    // Two workers: some two children ran at the same time (RFC 3339 strings of one format sort as times).
    bool overlap = false;
    for (std::size_t i = 0; i < kids.size(); ++i)
        for (std::size_t j = 0; j < kids.size(); ++j)
            if (i != j && kids[i]["started_at"] < kids[j]["finished_at"] &&
                kids[j]["started_at"] < kids[i]["finished_at"])
                overlap = true;
    EXPECT_TRUE(overlap) << kids.dump();
    // The parent is no child of anything, and the top-level list still has it.
    EXPECT_FALSE(parent.contains("parent_id"));
    EXPECT_EQ(children_of(c, kids[0]["id"]).size(), 0u);
}

TEST(DaemonChildJobs, OneWorkerDoesNotDeadlock) {
    DaemonFixture f({"--workers", "1"}, "gmdem-children-one-worker");
    auto c = f.daemon.client();
    const std::string id =
        submit(c, sweep_of(tiny_base(), {{{kE, 1.5e9}}, {{kE, 3e9}}, {{kE, 4.5e9}}}, "one worker"));
    const json parent = wait_status(c, id, "succeeded,failed", std::chrono::seconds(60));
    ASSERT_EQ(parent["status"], "succeeded") << parent.dump();
    const json kids = children_of(c, id);
    ASSERT_EQ(kids.size(), 3u);
    for (const auto& k : kids) EXPECT_EQ(k["status"], "succeeded");
    // A second sweep behind a plain job: all of it finishes on the one worker too.
    const std::string plain = submit(c, tiny_base());
    const std::string second = submit(c, sweep_of(tiny_base(), {{{kE, 2e9}}, {{kE, 2.5e9}}}, "second"));
    EXPECT_EQ(wait_status(c, plain, "succeeded,failed")["status"], "succeeded");
    EXPECT_EQ(wait_status(c, second, "succeeded,failed", std::chrono::seconds(60))["status"], "succeeded");
    EXPECT_EQ(children_of(c, second).size(), 2u);
}

TEST(DaemonChildJobs, CancellingTheParentCancelsItsChildren) {
    DaemonFixture f({"--workers", "2"}, "gmdem-children-cancel");
    auto c = f.daemon.client();
    // 5 mm/s: each child would run for many seconds.
    const std::string id = submit(
        c,
        sweep_of(tiny_base(5), {{{kE, 1.5e9}}, {{kE, 3e9}}, {{kE, 4.5e9}}, {{kE, 6e9}}}, "cancelled sweep"));
    json kids = wait_children(c, id, 2, "running", std::chrono::seconds(30));
    // Two at once: the parent lent its slot (a thread still claiming a job is not an idle one).
    ASSERT_GE(std::count_if(kids.begin(), kids.end(), [](const json& k) { return k["status"] == "running"; }),
              2)
        << kids.dump();
    auto r = c.request("POST", "/v1/jobs/" + id + ":cancel");
    EXPECT_EQ(r.status, 202) << r.body;
    const json parent = wait_status(c, id, "cancelled,succeeded,failed", std::chrono::seconds(20));
    EXPECT_EQ(parent["status"], "cancelled") << parent.dump();
    kids = wait_children(c, id, kids.size(), "cancelled", std::chrono::seconds(20));
    ASSERT_FALSE(kids.empty());
    for (const auto& k : kids) EXPECT_EQ(k["status"], "cancelled") << k.dump();
    // No child was started after the cancel: nothing of this sweep is left in the queue.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    for (const auto& k : children_of(c, id)) EXPECT_EQ(k["status"], "cancelled") << k.dump();
    EXPECT_EQ(c.request("GET", "/v1/jobs?status=queued").json()["jobs"].size(), 0u);
    EXPECT_EQ(c.request("GET", "/v1/jobs?status=running").json()["jobs"].size(), 0u);
}

TEST(DaemonChildJobs, AChildThatFailsAtRunTimeFailsAlone) {
    DaemonFixture f({"--workers", "2"}, "gmdem-children-fail");
    auto c = f.daemon.client();
    // moment_transfer without rotations passes validation and fails when the simulation is built; a negative
    // modulus fails validation, so that child never becomes a job.
    const json overrides = {
        {{kE, 3e9}}, {{"parameters.overrides.moment_transfer", true}}, {{kE, -1.0}}, {{kE, 1.5e9}}};
    const std::string id = submit(c, sweep_of(tiny_base(), overrides, "one bad child"));
    const json parent = wait_status(c, id, "succeeded,failed", std::chrono::seconds(60));
    ASSERT_EQ(parent["status"], "succeeded") << parent.dump();
    EXPECT_EQ(parent["summary"]["succeeded"], 2);
    EXPECT_EQ(parent["summary"]["failed"], 2);
    const json table = c.request("GET", "/v1/jobs/" + id + "/curve").json();
    const std::size_t status = column(table, "status"), error = column(table, "error"),
                      jid = column(table, "job_id");
    EXPECT_EQ(table["rows"][0][status], "succeeded");
    EXPECT_EQ(table["rows"][3][status], "succeeded");
    EXPECT_EQ(table["rows"][1][status], "failed");
    EXPECT_NE(table["rows"][1][error].get<std::string>().find("moment_transfer"), std::string::npos)
        << table.dump();
    EXPECT_EQ(table["rows"][2][status], "failed");
    EXPECT_NE(table["rows"][2][error].get<std::string>().find("particle_modulus_Pa"), std::string::npos)
        << table.dump();
    EXPECT_TRUE(table["rows"][2][jid].is_null());  // invalid: never submitted

    const json kids = children_of(c, id);
    ASSERT_EQ(kids.size(), 3u) << kids.dump();
    const json failed = c.request("GET", "/v1/jobs/" + table["rows"][1][jid].get<std::string>()).json();
    EXPECT_EQ(failed["status"], "failed");
    EXPECT_EQ(failed["parent_id"], id);
    EXPECT_NE(failed["problem"]["detail"].get<std::string>().find("moment_transfer"), std::string::npos)
        << failed.dump();
}

TEST(DaemonChildJobs, AfterKillAndRestartFinishedChildrenAreReused) {
    const auto dir = temp_dir("gmdem-children-restart");
    std::string id;
    json before;
    {
        Daemon d(dir, {"--workers", "1"});
        d.start();
        ASSERT_TRUE(d.wait_healthy());
        auto c = d.client();
        // Two quick children, then one that runs a few seconds (20 mm/s): killed while it runs.
        const json overrides = {{{"loading.numerical_speed_mm_s", 2000}, {kE, 3e9}},
                                {{"loading.numerical_speed_mm_s", 2000}, {kE, 1.5e9}},
                                {{"loading.numerical_speed_mm_s", 20}, {kE, 3e9}}};
        id = submit(c, sweep_of(tiny_base(), overrides, "killed sweep"));
        before = wait_children(c, id, 2, "succeeded", std::chrono::seconds(60));
        json kids = wait_children(c, id, 1, "running", std::chrono::seconds(30));
        ASSERT_EQ(kids.size(), 3u) << kids.dump();
        before = kids;
        ASSERT_EQ(before[0]["status"], "succeeded");
        ASSERT_EQ(before[1]["status"], "succeeded");
        d.signal(SIGKILL);
        EXPECT_EQ(d.wait_exit(std::chrono::seconds(10)), 128 + SIGKILL);
    }
    Daemon d(dir, {"--workers", "1"});
    d.start();
    ASSERT_TRUE(d.wait_healthy());
    auto c = d.client();
    const json parent = wait_status(c, id, "succeeded,failed", std::chrono::seconds(120));
    ASSERT_EQ(parent["status"], "succeeded") << parent.dump();
    EXPECT_EQ(parent["attempts"], 1);  // the kill cut a run short: no attempt used, one interruption
    EXPECT_EQ(parent["interruptions"], 1);
    EXPECT_EQ(parent["summary"]["children_reused"], 2);
    const json after = children_of(c, id);
    ASSERT_EQ(after.size(), 3u) << after.dump();  // nothing submitted twice
    for (std::size_t i = 0; i < 2; ++i) {
        EXPECT_EQ(after[i]["id"], before[i]["id"]);
        EXPECT_EQ(after[i]["attempts"], 1);  // not run again
        EXPECT_EQ(after[i]["finished_at"], before[i]["finished_at"]);
    }
    EXPECT_EQ(after[2]["id"], before[2]["id"]);
    EXPECT_EQ(after[2]["status"], "succeeded");
    EXPECT_EQ(after[2]["attempts"], 1);  // interrupted by the kill, then run to its end
    EXPECT_EQ(after[2]["interruptions"], 1);
    d.signal(SIGTERM);
    d.wait_exit(std::chrono::seconds(10));
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
}
