// gmdemd with its default executor: every simulation is a `gmdem worker` process of its own. A worker that
// crashes, overruns its limits or ignores SIGTERM fails (or is stopped) alone, and the daemon goes on.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "daemon_process.hpp"
#include "server/jobs/job_lifecycle.hpp"
#include "server/store/store.hpp"
#include "test_app.hpp"

using namespace gmdem::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// max_strain > 0: pulled only that far (the snapshot at 0.01), a shorter job.
json small_tensile(const std::string& label, double speed_mm_s = 500, double max_strain = 0) {
    json j = example_job("tensile-small");
    j["label"] = label;
    j["loading"]["numerical_speed_mm_s"] = speed_mm_s;
    if (max_strain > 0) {
        j["loading"]["max_strain"] = max_strain;
        j["numerics"]["snapshot_strains"] = {0.01};
    }
    return j;
}

std::string submit(const Daemon& d, const json& job) {
    auto r = d.client().request("POST", "/v1/jobs", job.dump());
    EXPECT_EQ(r.status, 201) << r.body;
    return r.json().value("id", "");
}

// Worker processes of this job id still alive (their command line names its run folder).
int live_workers(const std::string& job_id) {
    int n = 0;
    for (const auto& e : fs::directory_iterator("/proc")) {
        std::ifstream in(e.path() / "cmdline", std::ios::binary);
        std::string cmd((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        if (cmd.find("worker") != std::string::npos && cmd.find("/runs/" + job_id) != std::string::npos) ++n;
    }
    return n;
}

// Sets an environment variable for the daemons this test starts, and unsets it at the end.
struct ScopedEnv {
    std::vector<std::string> names;
    void set(const std::string& name, const std::string& value) {
        ::setenv(name.c_str(), value.c_str(), 1);
        names.push_back(name);
    }
    ~ScopedEnv() {
        for (const auto& n : names) ::unsetenv(n.c_str());
    }
};

}  // namespace

TEST(WorkerProcesses, ATensileJobInAWorkerGivesTheNumbersOfTheInProcessRun) {
    DaemonFixture local({"--workers", "1"}, "gmdem-workers-local");
    DaemonFixture inproc({"--workers", "1", "--executor", "in-process"}, "gmdem-workers-inproc");
    const std::string a = submit(local.daemon, small_tensile("same"));
    const std::string b = submit(inproc.daemon, small_tensile("same"));
    ASSERT_EQ(wait_status(local.daemon.client(), a, "succeeded,failed")["status"], "succeeded");
    ASSERT_EQ(wait_status(inproc.daemon.client(), b, "succeeded,failed")["status"], "succeeded");
    json ra = local.daemon.client().request("GET", "/v1/jobs/" + a + "/result").json();
    json rb = inproc.daemon.client().request("GET", "/v1/jobs/" + b + "/result").json();
    ra.erase("wall_seconds");
    rb.erase("wall_seconds");
    EXPECT_EQ(ra, rb);
    EXPECT_EQ(local.daemon.client().request("GET", "/v1/jobs/" + a + "/curve").json(),
              inproc.daemon.client().request("GET", "/v1/jobs/" + b + "/curve").json());
    // The worker's run folder: its job file, progress and log; the result folder: what the API serves.
    EXPECT_TRUE(fs::exists(local.dir / "runs" / a / "job.json"));
    EXPECT_TRUE(fs::exists(local.dir / "runs" / a / "worker.log"));
    const json listed = local.daemon.client().request("GET", "/v1/jobs/" + a + "/artifacts").json();
    std::set<std::string> names;
    for (const auto& f : listed["artifacts"]) names.insert(f["name"].get<std::string>());
    EXPECT_TRUE(names.count("result.h5") && names.count("result.xdmf")) << listed.dump();
}

TEST(WorkerProcesses, AWorkerThatCrashesFailsAloneNamingTheSignalAndTheDaemonGoesOn) {
    ScopedEnv env;
    env.set("GMDEM_TEST_WORKER_FAULT", "segv");
    env.set("GMDEM_TEST_WORKER_FAULT_LABEL", "crash-me");
    DaemonFixture f({"--workers", "2"}, "gmdem-workers-crash");
    const std::string crash = submit(f.daemon, small_tensile("crash-me"));
    const std::string fine = submit(f.daemon, small_tensile("fine"));
    const json crashed = wait_status(f.daemon.client(), crash, "succeeded,failed");
    ASSERT_EQ(crashed["status"], "failed") << crashed.dump();
    EXPECT_EQ(crashed["problem"]["type"], "urn:gmdem:problem:worker-crashed");
    EXPECT_NE(crashed["problem"]["detail"].get<std::string>().find("SIGSEGV"), std::string::npos)
        << crashed["problem"].dump();
    EXPECT_EQ(wait_status(f.daemon.client(), fine, "succeeded,failed")["status"], "succeeded");
    EXPECT_EQ(f.daemon.client().request("GET", "/v1/health").status, 200);
    // The daemon still runs jobs after the crash.
    const std::string after = submit(f.daemon, small_tensile("after"));
    EXPECT_EQ(wait_status(f.daemon.client(), after, "succeeded,failed")["status"], "succeeded");
}

TEST(WorkerProcesses, AJobPastItsTimeLimitFailsAloneWithThatReason) {
    // 3 s is about 25 times what the short job needs alone, so a loaded machine does not fail it too.
    DaemonFixture f({"--workers", "2", "--job-timeout", "3"}, "gmdem-workers-time");
    const std::string slow = submit(f.daemon, small_tensile("slow", 2));
    const std::string fast = submit(f.daemon, small_tensile("fast", 500, 0.02));
    const json ended = wait_status(f.daemon.client(), slow, "succeeded,failed", std::chrono::seconds(60));
    ASSERT_EQ(ended["status"], "failed") << ended.dump();
    EXPECT_EQ(ended["problem"]["type"], "urn:gmdem:problem:time-limit");
    EXPECT_NE(ended["problem"]["detail"].get<std::string>().find("--job-timeout"), std::string::npos);
    const json other = wait_status(f.daemon.client(), fast, "succeeded,failed");
    EXPECT_EQ(other["status"], "succeeded") << other.dump();
}

TEST(WorkerProcesses, AJobOverItsMemoryLimitFailsAloneWithThatReason) {
    ScopedEnv env;
    env.set("GMDEM_TEST_WORKER_FAULT", "alloc");
    env.set("GMDEM_TEST_WORKER_FAULT_LABEL", "greedy");
    DaemonFixture f({"--workers", "2", "--job-memory-mb", "400"}, "gmdem-workers-memory");
    const std::string greedy = submit(f.daemon, small_tensile("greedy"));
    const std::string modest = submit(f.daemon, small_tensile("modest"));
    const json ended = wait_status(f.daemon.client(), greedy, "succeeded,failed");
    ASSERT_EQ(ended["status"], "failed") << ended.dump();
    EXPECT_EQ(ended["problem"]["type"], "urn:gmdem:problem:memory-limit") << ended["problem"].dump();
    EXPECT_NE(ended["problem"]["detail"].get<std::string>().find("400 MB"), std::string::npos);
    EXPECT_EQ(wait_status(f.daemon.client(), modest, "succeeded,failed")["status"], "succeeded");
}

TEST(WorkerProcesses, AWorkerDeafToSigtermIsKilledAfterTheGracePeriodOnCancel) {
    ScopedEnv env;
    env.set("GMDEM_TEST_WORKER_FAULT", "hang");
    DaemonFixture f({"--workers", "1", "--cancel-grace", "1"}, "gmdem-workers-hang");
    const std::string id = submit(f.daemon, small_tensile("hang"));
    ASSERT_EQ(wait_status(f.daemon.client(), id, "running", std::chrono::seconds(20))["status"], "running");
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (live_workers(id) == 0 && std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ASSERT_EQ(live_workers(id), 1);
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(f.daemon.client().request("POST", "/v1/jobs/" + id + ":cancel").status, 202);
    const json ended =
        wait_status(f.daemon.client(), id, "cancelled,failed,succeeded", std::chrono::seconds(10));
    EXPECT_EQ(ended["status"], "cancelled") << ended.dump();
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(4));
    EXPECT_EQ(live_workers(id), 0);
}

TEST(WorkerProcesses, KillingTheDaemonTakesItsWorkersDownAndTheRestartRunsTheJob) {
    const auto dir = temp_dir("gmdem-workers-kill");
    std::string id;
    {
        Daemon d(dir, {"--workers", "1"});
        d.start();
        ASSERT_TRUE(d.wait_healthy());
        // Slow enough to be killed mid-run (about 4 s alone), short enough that the rerun is quick.
        id = submit(d, small_tensile("orphan?", 5, 0.05));
        ASSERT_EQ(wait_status(d.client(), id, "running", std::chrono::seconds(20))["status"], "running");
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
        while (live_workers(id) == 0 && std::chrono::steady_clock::now() < until)
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        ASSERT_EQ(live_workers(id), 1);
        d.signal(SIGKILL);
        EXPECT_EQ(d.wait_exit(std::chrono::seconds(5)), 128 + SIGKILL);
        const auto gone = std::chrono::steady_clock::now() + std::chrono::seconds(5);
        while (live_workers(id) > 0 && std::chrono::steady_clock::now() < gone)
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        EXPECT_EQ(live_workers(id), 0) << "the worker outlived its daemon";
    }
    Daemon d(dir, {"--workers", "1"});
    d.start();
    ASSERT_TRUE(d.wait_healthy());
    const json job = wait_status(d.client(), id, "succeeded,failed", std::chrono::seconds(120));
    EXPECT_EQ(job["status"], "succeeded") << job.dump();
    d.signal(SIGTERM);
    d.wait_exit(std::chrono::seconds(10));
    fs::remove_all(dir);
}

TEST(WorkerProcesses, AResultTheWorkerCommittedBeforeTheDaemonDiedIsTakenAtRestartNotRunAgain) {
    const auto dir = temp_dir("gmdem-workers-committed");
    std::string id;
    json committed_summary;
    {
        // The state a crash leaves: the job claimed (running) and its worker's result committed.
        gmdem::server::Store store(dir / "gmdem.sqlite");
        gmdem::server::NewJob nj;
        nj.kind = "tensile";
        nj.label = "committed";
        json job = small_tensile("committed");
        nj.job = job;
        nj.request_hash = "x";
        // Resolve the parameters as a submission would: run the job through gmdem once to get its resolved
        // form.
        const auto staging = dir / "staging";
        fs::create_directories(staging);
        std::ofstream(staging / "in.json") << job.dump();
        const std::string gmdem = std::string(GMDEM_BINARY_DIR) + "/engine/gmdem";
        const std::string cmd = "GMDEM_SCHEMA_DIR=" + std::string(GMDEM_SOURCE_DIR) + "/schemas " + gmdem +
                                " run " + (staging / "in.json").string() + " --out " +
                                (staging / "out").string() + " -q > /dev/null";
        ASSERT_EQ(std::system(cmd.c_str()), 0);
        const json resolved = read_json(staging / "out" / "job.json");
        nj.resolved_parameters = resolved["parameters"]["inline"];
        const auto inserted = store.insert_job(nj);
        id = inserted.job.id;
        const auto claimed = store.claim_next("test");
        ASSERT_TRUE(claimed && claimed->id == id);
        fs::create_directories(dir / "runs" / id);
        std::ofstream(dir / "runs" / id / "job.json")
            << gmdem::server::JobLifecycle::engine_job(*claimed).dump();
        const std::string worker = gmdem + " worker " + (dir / "runs" / id / "job.json").string() + " " +
                                   (dir / "artifacts" / id).string() + " 2> /dev/null";
        ASSERT_EQ(std::system(worker.c_str()), 0);
        committed_summary = read_json(dir / "artifacts" / id / "summary.json");
    }
    Daemon d(dir, {"--workers", "1"});
    d.start();
    ASSERT_TRUE(d.wait_healthy());
    const json job = wait_status(d.client(), id, "succeeded,failed", std::chrono::seconds(30));
    EXPECT_EQ(job["status"], "succeeded") << job.dump();
    EXPECT_EQ(job["attempts"], 1);
    EXPECT_EQ(d.client().request("GET", "/v1/jobs/" + id + "/result").json(), committed_summary);
    EXPECT_FALSE(fs::exists(dir / "runs" / id / "worker.log")) << "the job ran again";
    d.signal(SIGTERM);
    d.wait_exit(std::chrono::seconds(10));
    fs::remove_all(dir);
}
