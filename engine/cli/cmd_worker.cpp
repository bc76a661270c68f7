// gmdem worker JOB_FILE ARTIFACT_DIR: one job run for gmdemd, in its own process (locally or as a Slurm job).
// The file contract is engine/io/worker_files.hpp; the exit codes are the CLI's plus kExitBusy.
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <new>
#include <thread>
#include <vector>

#include "engine/cli/commands.hpp"
#include "engine/cli/job_input.hpp"
#include "engine/cli/run_options.hpp"
#include "engine/cli/staging_dir.hpp"
#include "engine/io/job_runner.hpp"
#include "engine/io/worker_files.hpp"

namespace gmdem::cli {

namespace {

namespace wf = io::worker_files;
namespace fs = std::filesystem;

struct WorkerArgs {
    std::string job_file;
    std::string artifact_dir;
    int threads = 0;
    std::size_t memory_mb = 0;
    double time_limit_s = 0;
};

void write_problem(const fs::path& run_dir, const std::string& type, const std::string& title,
                   const std::string& detail) {
    const nlohmann::json p = {{"type", "urn:gmdem:problem:" + type}, {"title", title}, {"detail", detail}};
    try {
        wf::write_atomically(run_dir / wf::kProblem, p.dump() + "\n");
    } catch (const std::exception& e) {
        std::cerr << "gmdem worker: " << e.what() << "\n";
    }
    std::cerr << "gmdem worker: " << title << ": " << detail << "\n";
}

// Test-only faults, so the daemon's supervision can be tested against a worker that really crashes:
// GMDEM_TEST_WORKER_FAULT = segv | abort | hang | alloc, for jobs whose label is
// GMDEM_TEST_WORKER_FAULT_LABEL (every job when that is unset).
void inject_test_fault(const nlohmann::json& job) {
    const char* fault = std::getenv("GMDEM_TEST_WORKER_FAULT");
    if (!fault || !*fault) return;
    const char* label = std::getenv("GMDEM_TEST_WORKER_FAULT_LABEL");
    if (label && *label && job.value("label", std::string()) != label) return;
    const std::string f = fault;
    if (f == "segv") std::raise(SIGSEGV);
    if (f == "abort") std::abort();
    if (f == "hang") {  // deaf to SIGTERM: only SIGKILL ends it
        std::signal(SIGTERM, SIG_IGN);
        for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
    }
    if (f == "alloc") {  // grows until the memory limit stops it
        std::vector<std::unique_ptr<char[]>> blocks;
        for (;;) {
            blocks.emplace_back(new char[64 << 20]);
            std::memset(blocks.back().get(), 1, 64 << 20);
        }
    }
}

// Writes progress.json at most four times a second (and always the last word, fraction 1).
class ProgressFile {
  public:
    explicit ProgressFile(fs::path path) : path_(std::move(path)), start_(std::chrono::steady_clock::now()) {}
    void write(const io::Progress& p, bool force = false) {
        const auto now = std::chrono::steady_clock::now();
        if (!force && now - last_ < std::chrono::milliseconds(250)) return;
        last_ = now;
        const double elapsed = std::chrono::duration<double>(now - start_).count();
        const nlohmann::json j = {{"fraction", p.fraction},
                                  {"step", p.step},
                                  {"message", p.message},
                                  {"elapsed_s", elapsed},
                                  {"pid", static_cast<long>(::getpid())}};
        try {
            wf::write_atomically(path_, j.dump() + "\n");
        } catch (const std::exception& e) {  // progress is advisory: the run goes on
            std::cerr << "gmdem worker: progress not written: " << e.what() << "\n";
        }
    }

  private:
    fs::path path_;
    std::chrono::steady_clock::time_point start_, last_{};
};

int run_worker(const WorkerArgs& args) {
    const fs::path job_file = args.job_file;
    const fs::path run_dir = job_file.has_parent_path() ? job_file.parent_path() : fs::path(".");
    const fs::path artifact_dir = args.artifact_dir;
    // Run twice (a scheduler that starts a finished job again): the first result stands.
    if (wf::result_committed(artifact_dir)) {
        std::cerr << "gmdem worker: " << artifact_dir.string() << " already holds this job's result\n";
        return kExitOk;
    }
    const int lock_fd = ::open((run_dir / wf::kLock).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock_fd < 0) {
        std::cerr << "gmdem worker: cannot open " << (run_dir / wf::kLock).string() << ": "
                  << std::strerror(errno) << "\n";
        return kExitUnreadable;
    }
    if (::flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
        std::cerr << "gmdem worker: another worker runs this job (" << (run_dir / wf::kLock).string()
                  << ")\n";
        return wf::kExitBusy;
    }
    if (wf::result_committed(artifact_dir)) return kExitOk;  // it finished while we waited for the lock
    std::error_code ec;
    fs::remove(run_dir / wf::kProblem, ec);  // a previous attempt's

    if (args.memory_mb > 0) {
        const rlim_t bytes = static_cast<rlim_t>(args.memory_mb) << 20;
        const rlimit lim{bytes, bytes};
        if (::setrlimit(RLIMIT_AS, &lim) != 0)
            std::cerr << "gmdem worker: cannot set the memory limit: " << std::strerror(errno) << "\n";
    }
    const auto job = wf::read_json(job_file);
    if (!job || !job->is_object()) {
        write_problem(run_dir, "bad-input", "The job file is unreadable",
                      job_file.string() + " is missing or is not a JSON object");
        return kExitBadInput;
    }

    const std::atomic<bool>* interrupted = arm_interrupt_flag();
    // The time limit stops the run at its next safe point, as a cancel does, and names itself.
    std::atomic<bool> stop{false}, timed_out{false}, done{false};
    std::thread watchdog;
    const auto started = std::chrono::steady_clock::now();
    watchdog = std::thread([&] {
        while (!done.load()) {
            if (interrupted->load()) stop = true;
            if (args.time_limit_s > 0 && std::chrono::steady_clock::now() - started >
                                             std::chrono::duration<double>(args.time_limit_s)) {
                timed_out = true;
                stop = true;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
    });
    struct JoinOnExit {
        std::atomic<bool>& done;
        std::thread& t;
        ~JoinOnExit() {
            done = true;
            if (t.joinable()) t.join();
        }
    } join_on_exit{done, watchdog};

    ProgressFile progress(run_dir / wf::kProgress);
    progress.write(io::Progress{0.0, 0, "starting"}, true);
    try {
        inject_test_fault(*job);  // inside the try: an "alloc" fault ends as a real job's bad_alloc does
        StagingDir staging(artifact_dir);
        io::RunContext ctx;
        ctx.on_progress = [&progress](const io::Progress& p) { progress.write(p); };
        ctx.cancel = &stop;
        ctx.artifact_dir = staging.path();
        ctx.threads = args.threads;
        io::RunOutcome outcome = io::run_job(*job, ctx);
        wf::write_atomically(staging.path() / wf::kSummary, outcome.summary.dump() + "\n");
        wf::write_atomically(staging.path() / wf::kCurve, outcome.curve.dump() + "\n");
        if (wf::result_committed(artifact_dir)) return kExitOk;  // a twin committed first
        staging.commit(true);  // a folder without a summary is an earlier attempt's leftover
        progress.write(io::Progress{1.0, 0, "done"}, true);
        return kExitOk;
    } catch (const io::JobCancelled&) {
        if (timed_out) {
            write_problem(run_dir, "time-limit", "The job ran past its time limit",
                          "stopped after " + std::to_string(static_cast<long>(args.time_limit_s)) +
                              " s, the wall-time limit for a job (gmdemd --job-timeout)");
            return kExitJobFailed;
        }
        std::cerr << "gmdem worker: cancelled; nothing committed\n";
        return kExitCancelled;
    } catch (const io::JobError& e) {
        write_problem(run_dir, "job-error", "The job failed", e.what());
        return kExitJobFailed;
    } catch (const std::bad_alloc&) {
        if (args.memory_mb > 0)
            write_problem(
                run_dir, "memory-limit", "The job ran out of memory",
                "it needed more than its limit of " + std::to_string(args.memory_mb) +
                    " MB (gmdemd --job-memory-mb); reduce the specimen (scale, layers) or raise the "
                    "limit");
        else
            write_problem(run_dir, "out-of-memory", "The job ran out of memory",
                          "reduce the specimen (scale, layers) or raise the sphere size");
        return kExitJobFailed;
    } catch (const std::exception& e) {
        write_problem(run_dir, "internal-error", "The job failed",
                      std::string("unexpected error: ") + e.what());
        return kExitJobFailed;
    }
}

}  // namespace

void add_worker_command(CLI::App& app, int& exit_code) {
    auto args = std::make_shared<WorkerArgs>();
    auto* cmd = app.add_subcommand(
        "worker",
        "Run one job for gmdemd: JOB_FILE (resolved) in, progress.json and problem.json beside it, "
        "ARTIFACT_DIR committed all or nothing (exit 0 also when it was committed before; 75: another worker "
        "holds the job)");
    cmd->add_option("job", args->job_file, "the resolved job file, RUN_DIR/job.json")->required();
    cmd->add_option("artifact_dir", args->artifact_dir, "the job's result folder, made by one rename")
        ->required();
    cmd->add_option("--threads,-j", args->threads,
                    "engine threads (0: the job's numerics.threads, or all cores)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--memory-mb", args->memory_mb, "address-space limit of this process in MiB (0: none)");
    cmd->add_option("--time-limit-s", args->time_limit_s, "stop the run after this many seconds (0: none)")
        ->check(CLI::NonNegativeNumber);
    cmd->callback([args, &exit_code] { exit_code = run_worker(*args); });
}

}  // namespace gmdem::cli
