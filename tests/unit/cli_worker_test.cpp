// gmdem worker: the process gmdemd runs for each simulation. Its result must equal `gmdem run`'s, appear all
// at once, be committed once however often the worker is started, and say why when the job fails or is
// stopped.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "cli_test_support.hpp"

using namespace gmdem_test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// A resolved job as gmdemd writes it (parameters inline), taken from `gmdem run`'s result folder.
struct ResolvedJob {
    json job;
    json summary;
    std::string curve_csv;
};

ResolvedJob resolved(const ScratchDir& dir, const std::string& example,
                     const json& changes = json::object()) {
    json j = read_json(kExamples / (example + ".json"));
    j.merge_patch(changes);
    const auto file = dir.write_json("input.json", j);
    const auto r = run_cli(
        {"run", file.string(), "--out", (dir.path / "reference").string(), "-q", "-j", "1"}, dir.path);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return {read_json(dir.path / "reference" / "job.json"),
            read_json(dir.path / "reference" / "summary.json"), slurp(dir.path / "reference" / "curve.csv")};
}

std::vector<std::string> staging_leftovers(const fs::path& artifact_dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(artifact_dir.parent_path()))
        if (e.path().filename().string().rfind(artifact_dir.filename().string() + ".", 0) == 0)
            out.push_back(e.path().filename().string());
    return out;
}

pid_t start_worker(const fs::path& job_file, const fs::path& artifact_dir, const fs::path& log) {
    const pid_t pid = ::fork();
    if (pid == 0) {
        const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(fd, 2);
        ::execl(kGmdem.c_str(), kGmdem.c_str(), "worker", job_file.c_str(), artifact_dir.c_str(), "--threads",
                "1", static_cast<char*>(nullptr));
        ::_exit(127);
    }
    return pid;
}

}  // namespace

TEST(CliWorker, CommitsTheSameNumbersAsRunAndTheWholeResultAtOnce) {
    ScratchDir dir("worker-same");
    const ResolvedJob ref = resolved(dir, "tensile-small");
    fs::create_directories(dir.path / "run");
    const auto job_file = dir.write_json("run/job.json", ref.job);
    const fs::path art = dir.path / "artifacts" / "J1";
    const auto r = run_cli({"worker", job_file.string(), art.string(), "--threads", "1"}, dir.path);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* f : {"summary.json", "curve.json", "result.h5", "result.xdmf"})
        EXPECT_TRUE(fs::is_regular_file(art / f)) << f;
    EXPECT_TRUE(staging_leftovers(art).empty());
    json summary = read_json(art / "summary.json"), expected = ref.summary;
    summary.erase("wall_seconds");
    expected.erase("wall_seconds");
    EXPECT_EQ(summary, expected);
    // The curve as JSON holds the same doubles as run's shortest-round-trip CSV.
    const json curve = read_json(art / "curve.json");
    const auto csv = lines(ref.curve_csv);
    ASSERT_EQ(csv.size(), curve["rows"].size() + 1);
    for (std::size_t i = 0; i < curve["rows"].size(); i += 7) {
        std::stringstream row(csv[i + 1]);
        std::string cell;
        for (std::size_t k = 0; std::getline(row, cell, ','); ++k)
            EXPECT_EQ(std::stod(cell), curve["rows"][i][k].get<double>()) << "row " << i << " column " << k;
    }
    const json progress = read_json(dir.path / "run" / "progress.json");
    EXPECT_EQ(progress["fraction"], 1.0);
}

TEST(CliWorker, ASecondRunOfACommittedJobLeavesTheFirstResult) {
    ScratchDir dir("worker-twice");
    const ResolvedJob ref = resolved(dir, "tensile-small");
    fs::create_directories(dir.path / "run");
    const auto job_file = dir.write_json("run/job.json", ref.job);
    const fs::path art = dir.path / "artifacts" / "J2";
    ASSERT_EQ(run_cli({"worker", job_file.string(), art.string()}, dir.path).exit_code, 0);
    const auto first = fs::last_write_time(art / "summary.json");
    const std::string first_summary = slurp(art / "summary.json");
    const auto again = run_cli({"worker", job_file.string(), art.string()}, dir.path);
    EXPECT_EQ(again.exit_code, 0) << again.err;
    EXPECT_NE(again.err.find("already holds"), std::string::npos) << again.err;
    EXPECT_EQ(fs::last_write_time(art / "summary.json"), first);
    EXPECT_EQ(slurp(art / "summary.json"), first_summary);
    EXPECT_TRUE(staging_leftovers(art).empty());
}

TEST(CliWorker, AJobLockedByAnotherWorkerIsLeftToIt) {
    ScratchDir dir("worker-locked");
    const ResolvedJob ref = resolved(dir, "tensile-small");
    fs::create_directories(dir.path / "run");
    const auto job_file = dir.write_json("run/job.json", ref.job);
    const int fd = ::open((dir.path / "run" / "worker.lock").c_str(), O_RDWR | O_CREAT, 0644);
    ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
    const fs::path art = dir.path / "artifacts" / "J3";
    const auto r = run_cli({"worker", job_file.string(), art.string()}, dir.path);
    ::close(fd);
    EXPECT_EQ(r.exit_code, 75) << r.err;
    EXPECT_FALSE(fs::exists(art));
}

TEST(CliWorker, SigtermStopsTheRunAndLeavesNoResultAndNoStagingFolder) {
    ScratchDir dir("worker-term");
    // A slow loading speed: the run takes several seconds, so SIGTERM lands in the middle of it.
    const ResolvedJob ref = resolved(dir, "tensile-small", {{"loading", {{"numerical_speed_mm_s", 500}}}});
    json slow = ref.job;
    slow["loading"]["numerical_speed_mm_s"] = 5;
    fs::create_directories(dir.path / "run");
    const auto job_file = dir.write_json("run/job.json", slow);
    const fs::path art = dir.path / "artifacts" / "J4";
    const pid_t pid = start_worker(job_file, art, dir.path / "worker.log");
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    bool started = false;
    while (!started && std::chrono::steady_clock::now() < end) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        try {
            started = read_json(dir.path / "run" / "progress.json").value("fraction", 0.0) > 0.0;
        } catch (const std::exception&) {
        }
    }
    ASSERT_TRUE(started) << slurp(dir.path / "worker.log");
    ::kill(pid, SIGTERM);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(dir.path / "worker.log");
    EXPECT_FALSE(fs::exists(art));
    EXPECT_TRUE(staging_leftovers(art).empty());
    EXPECT_FALSE(fs::exists(dir.path / "run" / "problem.json"));
}

TEST(CliWorker, ARunPastItsTimeLimitStopsAndSaysSo) {
    ScratchDir dir("worker-time");
    const ResolvedJob ref = resolved(dir, "tensile-small");
    json slow = ref.job;
    slow["loading"]["numerical_speed_mm_s"] = 5;
    fs::create_directories(dir.path / "run");
    const auto job_file = dir.write_json("run/job.json", slow);
    const fs::path art = dir.path / "artifacts" / "J5";
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = run_cli({"worker", job_file.string(), art.string(), "--time-limit-s", "1"}, dir.path);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(20));
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_FALSE(fs::exists(art));
    const json problem = read_json(dir.path / "run" / "problem.json");
    EXPECT_EQ(problem["type"], "urn:gmdem:problem:time-limit");
    EXPECT_NE(problem["detail"].get<std::string>().find("--job-timeout"), std::string::npos);
}

TEST(CliWorker, AJobThatFailsWritesItsReasonAndNoResult) {
    ScratchDir dir("worker-fail");
    const ResolvedJob ref = resolved(dir, "tensile-small");
    json bad = ref.job;
    bad["specimen"]["shape"] =
        "triangle";  // past the schema (the daemon validated it): the engine refuses it
    fs::create_directories(dir.path / "run");
    const auto job_file = dir.write_json("run/job.json", bad);
    const fs::path art = dir.path / "artifacts" / "J6";
    const auto r = run_cli({"worker", job_file.string(), art.string()}, dir.path);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_FALSE(fs::exists(art));
    EXPECT_TRUE(staging_leftovers(art).empty());
    const json problem = read_json(dir.path / "run" / "problem.json");
    EXPECT_EQ(problem["type"], "urn:gmdem:problem:job-error") << problem.dump();
    EXPECT_FALSE(problem["detail"].get<std::string>().empty());
}

TEST(CliWorker, AJobOverItsMemoryLimitFailsNamingTheLimit) {
    ScratchDir dir("worker-memory");
    // A 150 mm x 300 mm sheet of 0.3 mm spheres (about 6e5) needs several hundred MiB; the small strip of
    // the same job runs in about 25 MiB of resident memory. The time limit only bounds a failing test.
    ResolvedJob big = resolved(dir, "tensile-small");
    big.job["specimen"]["width_mm"] = 150;
    big.job["specimen"]["length_mm"] = 300;
    big.job["specimen"]["grip_length_mm"] = 10;
    big.job["specimen"]["grip_length_modeled_mm"] = 5;
    fs::create_directories(dir.path / "run");
    const auto job_file = dir.write_json("run/job.json", big.job);
    const fs::path art = dir.path / "artifacts" / "J7";
    const auto r = run_cli(
        {"worker", job_file.string(), art.string(), "--memory-mb", "300", "--time-limit-s", "120"}, dir.path);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_FALSE(fs::exists(art));
    const json problem = read_json(dir.path / "run" / "problem.json");
    EXPECT_EQ(problem["type"], "urn:gmdem:problem:memory-limit") << problem.dump();
    EXPECT_NE(problem["detail"].get<std::string>().find("300 MB"), std::string::npos) << problem.dump();
}
