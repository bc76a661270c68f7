#include "server/jobs/slurm_launcher.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>
#include <sstream>

#include "engine/io/worker_files.hpp"
#include "server/util/subprocess.hpp"

namespace gmdem::server {

namespace {

namespace fs = std::filesystem;
namespace wf = io::worker_files;
using Clock = std::chrono::steady_clock;
constexpr auto kCommandTimeout = std::chrono::seconds(30);

nlohmann::json problem(const std::string& type, const std::string& title, const std::string& detail) {
    return {{"type", "urn:gmdem:problem:" + type}, {"title", title}, {"detail", detail}};
}

std::string shell_quote(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

std::string one_line(std::string s) {
    for (char& c : s)
        if (c == '\n' || c == '\r') c = ' ';
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s;
}

// Slurm states in which a job may still run (or run again).
bool is_live_state(const std::string& s) {
    static const std::set<std::string> live = {
        "PENDING",      "RUNNING",  "CONFIGURING", "COMPLETING", "SUSPENDED", "REQUEUED",     "REQUEUE_FED",
        "REQUEUE_HOLD", "RESIZING", "SIGNALING",   "STAGE_OUT",  "STOPPED",   "RESV_DEL_HOLD"};
    return live.count(s) > 0;
}

// A worker holds RUN_DIR/worker.lock while it runs, wherever it runs: taking the lock tells that none does.
bool a_worker_holds_the_lock(const WorkerPaths& paths) {
    const int fd = ::open((paths.run_dir / wf::kLock).c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;
    const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
    if (!held) ::flock(fd, LOCK_UN);
    ::close(fd);
    return held;
}

struct FinishedRecord {
    std::string id, state, exit_code;  // exit_code as Slurm prints it, "CODE:SIGNAL"
};

// Slurm's record of the last run named `name` that ended: accounting where it exists, else the jobcomp file
// (`sacct -c`). nullopt when neither knows it.
std::optional<FinishedRecord> finished_record(const std::string& name) {
    const std::vector<std::string> fields = {"-n", "-P", "-o", "JobIDRaw,JobName,State,ExitCode",
                                             "--name=" + name};
    for (bool completion : {false, true}) {
        std::vector<std::string> argv = {"sacct"};
        if (completion)
            argv.push_back("-c");
        else
            argv.push_back("-X");
        argv.insert(argv.end(), fields.begin(), fields.end());
        const CommandResult r = run_command(argv, kCommandTimeout);
        if (!r.ok()) continue;
        std::optional<FinishedRecord> last;
        std::istringstream lines(r.out);
        std::string line;
        while (std::getline(lines, line)) {
            std::vector<std::string> f;
            std::stringstream ls(line);
            std::string x;
            while (std::getline(ls, x, '|')) f.push_back(x);
            if (f.size() < 4 || f[1] != name || is_live_state(f[2])) continue;
            // States read "CANCELLED by 0": the first word is the state.
            last = FinishedRecord{f[0], f[2].substr(0, f[2].find(' ')), f[3]};
        }
        if (last) return last;
    }
    return std::nullopt;
}

}  // namespace

std::string slurm_job_name(const std::string& job_id) {
    return "gmdem-" + job_id;
}

SlurmLauncher::SlurmLauncher(SlurmOptions options) : options_(std::move(options)) {
    monitor_ = std::thread([this] { monitor_loop(); });
}

SlurmLauncher::~SlurmLauncher() {
    {
        std::lock_guard lock(mutex_);
        stop_ = true;
    }
    cv_.notify_all();
    if (monitor_.joinable()) monitor_.join();
}

void SlurmLauncher::monitor_loop() {
    std::unique_lock lock(mutex_);
    while (!stop_) {
        if (watchers_ == 0) {
            cv_.wait(lock, [&] { return stop_ || watchers_ > 0; });
            continue;
        }
        lock.unlock();
        const CommandResult r =
            run_command({"squeue", "--me", "-h", "-t", "all", "-o", "%i|%j|%T|%r"}, kCommandTimeout);
        std::map<std::string, std::vector<SlurmJob>> by_name;
        if (r.ok()) {
            std::istringstream lines(r.out);
            std::string line;
            while (std::getline(lines, line)) {
                std::vector<std::string> f;
                std::stringstream ls(line);
                std::string x;
                while (std::getline(ls, x, '|')) f.push_back(x);
                if (f.size() >= 3 && f[1].rfind("gmdem-", 0) == 0)
                    by_name[f[1]].push_back({f[0], f[2], f.size() > 3 ? f[3] : ""});
            }
        }
        lock.lock();
        ++snapshot_.generation;
        snapshot_.ok = r.ok();
        if (r.ok()) {
            snapshot_.by_name = std::move(by_name);
            snapshot_.error.clear();
        } else {
            snapshot_.error = one_line(r.err);
        }
        cv_.notify_all();
        cv_.wait_for(lock, std::chrono::milliseconds(options_.poll_interval_ms), [&] { return stop_; });
    }
}

SlurmLauncher::Snapshot SlurmLauncher::next_snapshot(std::uint64_t after, const WorkerWatch& watch) {
    std::unique_lock lock(mutex_);
    // Wake at least every 100 ms, so a cancel or the daemon stopping is acted on without waiting for squeue.
    cv_.wait_for(lock, std::chrono::milliseconds(100), [&] {
        return stop_ || snapshot_.generation > after || (watch.cancel && watch.cancel->load()) ||
               (watch.stopping && watch.stopping->load());
    });
    return snapshot_;
}

std::string SlurmLauncher::batch_script(const WorkerTask& task) const {
    std::ostringstream cmd;
    bool first = true;
    for (const auto& a : worker_command(options_.binary, task.paths, options_.limits)) {
        cmd << (first ? "" : " ") << shell_quote(a);
        first = false;
    }
    const std::string problem_file = shell_quote((task.paths.run_dir / wf::kProblem).string());
    const std::string tmp = shell_quote((task.paths.run_dir / wf::kProblem).string() + ".tmp");
    std::ostringstream s;
    s << "#!/bin/sh\n"
      << "# gmdem job " << task.job_id << ", attempt " << task.attempt
      << ": written by gmdemd for sbatch (server/jobs/slurm_launcher.cpp)\n"
      << cmd.str() << "\n"
      << "rc=$?\n"
      << "# A worker that dies of a signal cannot say so itself.\n"
      << "if [ \"$rc\" -gt 128 ] && [ \"$rc\" -ne 130 ] && [ ! -e " << problem_file << " ]; then\n"
      << "  printf '{\"type\":\"urn:gmdem:problem:worker-crashed\",\"title\":\"The worker process crashed\","
         "\"detail\":\"the worker process was killed by signal %d on %s (Slurm job %s)\",\"signal\":%d}\\n' "
         "$((rc - 128)) \"$(hostname)\" \"$SLURM_JOB_ID\" $((rc - 128)) > "
      << tmp << " && mv " << tmp << " " << problem_file << "\n"
      << "elif [ \"$rc\" -eq 127 ] && [ ! -e " << problem_file << " ]; then\n"
      << "  printf '{\"type\":\"urn:gmdem:problem:worker-start\",\"title\":\"The worker could not be "
         "started\","
         "\"detail\":\"cannot execute %s on %s (gmdemd --worker-binary)\"}\\n' "
      << shell_quote(options_.binary.string()) << " \"$(hostname)\" > " << tmp << " && mv " << tmp << " "
      << problem_file << "\n"
      << "fi\n"
      << "exit $rc\n";
    return s.str();
}

std::vector<std::string> SlurmLauncher::sbatch_command(const WorkerTask& task) const {
    std::vector<std::string> argv = {"sbatch",
                                     "--parsable",
                                     "--job-name=" + slurm_job_name(task.job_id),
                                     "--comment=gmdem:" + task.job_id + ":" + std::to_string(task.attempt),
                                     "--output=" + (task.paths.run_dir / "slurm-%j.log").string(),
                                     "--open-mode=append",
                                     "--chdir=" + task.paths.run_dir.string(),
                                     "--ntasks=1",
                                     "--cpus-per-task=" + std::to_string(options_.limits.threads)};
    if (!options_.partition.empty()) argv.push_back("--partition=" + options_.partition);
    if (!options_.account.empty()) argv.push_back("--account=" + options_.account);
    if (options_.limits.memory_mb > 0) argv.push_back("--mem=" + std::to_string(options_.limits.memory_mb));
    // Slurm's own limit is the backstop: the worker stops itself at the limit and says so.
    if (options_.limits.time_limit_s > 0) {
        const double grace_s = std::chrono::duration<double>(options_.cancel_grace).count();
        argv.push_back("--time=" + std::to_string(static_cast<long>(std::ceil(
                                                      (options_.limits.time_limit_s + grace_s) / 60.0)) +
                                                  1));
    }
    argv.insert(argv.end(), options_.extra_args.begin(), options_.extra_args.end());
    argv.push_back((task.paths.run_dir / "job.sbatch").string());
    return argv;
}

WorkerReport SlurmLauncher::run(const WorkerTask& task, const WorkerWatch& watch) {
    WorkerReport report;
    try {
        wf::write_atomically(task.paths.run_dir / "job.sbatch", batch_script(task));
    } catch (const std::exception& e) {
        report.end = WorkerEnd::Lost;
        report.problem = problem("worker-start", "The job could not be submitted", e.what());
        return report;
    }
    const auto argv = sbatch_command(task);
    const auto give_up = Clock::now() + options_.submit_retry_for;
    std::string slurm_id;
    for (int tries = 1;; ++tries) {
        if (watch.cancel && watch.cancel->load()) {
            report.end = WorkerEnd::Cancelled;
            return report;
        }
        const CommandResult r = run_command(argv, kCommandTimeout);
        if (r.ok()) {
            slurm_id = one_line(r.out.substr(0, r.out.find(';')));
            break;
        }
        const std::string why = one_line(r.err.empty() ? r.out : r.err);
        // A refusal (a bad partition, account or option) does not get better by asking again.
        if (why.find("nvalid") != std::string::npos || why.find("unrecognized") != std::string::npos ||
            why.find("not recognized") != std::string::npos) {
            report.end = WorkerEnd::Failed;
            report.problem = problem("slurm-refused", "Slurm refused the job", "sbatch: " + why);
            return report;
        }
        if (Clock::now() > give_up) {
            report.end = WorkerEnd::Lost;
            report.problem = problem("slurm-unavailable", "Slurm did not take the job",
                                     "sbatch failed " + std::to_string(tries) + " times: " + why);
            return report;
        }
        if (tries == 1)
            std::cerr << "gmdemd: job " << task.job_id << ": sbatch failed (retrying): " << why << "\n";
        std::this_thread::sleep_for(std::chrono::seconds(std::min(tries, 5)));
    }
    if (watch.on_submitted) watch.on_submitted(slurm_id);
    return wait_for(task, watch);
}

std::set<std::string> SlurmLauncher::live_job_ids() {
    const CommandResult r =
        run_command({"squeue", "--me", "-h", "-t", "all", "-o", "%j|%T"}, kCommandTimeout);
    if (!r.ok()) throw std::runtime_error("squeue failed: " + one_line(r.err.empty() ? r.out : r.err));
    std::set<std::string> ids;
    std::istringstream lines(r.out);
    std::string line;
    const std::string prefix = slurm_job_name("");
    while (std::getline(lines, line)) {
        const auto bar = line.find('|');
        if (bar == std::string::npos || line.rfind(prefix, 0) != 0) continue;
        if (is_live_state(line.substr(bar + 1))) ids.insert(line.substr(prefix.size(), bar - prefix.size()));
    }
    return ids;
}

WorkerReport SlurmLauncher::reattach(const WorkerTask& task, const std::string& handle,
                                     const WorkerWatch& watch) {
    (void)handle;  // informational: the run is found by its name
    return wait_for(task, watch);
}

WorkerReport SlurmLauncher::wait_for(const WorkerTask& task, const WorkerWatch& watch) {
    const std::string name = slurm_job_name(task.job_id);
    {
        std::lock_guard lock(mutex_);
        ++watchers_;
    }
    cv_.notify_all();
    struct Unwatch {
        SlurmLauncher& l;
        ~Unwatch() {
            std::lock_guard lock(l.mutex_);
            --l.watchers_;
        }
    } unwatch{*this};

    WorkerReport report;
    report.resources = {{"launcher", "slurm"}};
    std::uint64_t generation = 0;
    int polls_without_it = 0;
    bool cancel_sent = false;
    fs::file_time_type progress_mtime{};
    const auto finish = [&](WorkerEnd end, nlohmann::json p = nullptr) {
        report.end = end;
        report.problem = std::move(p);
        return report;
    };
    for (;;) {
        const Snapshot snap = next_snapshot(generation, watch);
        const bool fresh = snap.generation > generation;
        generation = snap.generation;
        if (watch.on_progress)
            if (auto p = read_worker_progress(task.paths, progress_mtime)) watch.on_progress(*p);
        if (wf::result_committed(task.paths.artifact_dir)) return finish(WorkerEnd::Finished);
        if (watch.stopping && watch.stopping->load()) return finish(WorkerEnd::Detached);
        if (watch.cancel && watch.cancel->load() && !cancel_sent) {
            const CommandResult r = run_command({"scancel", "--me", "--name=" + name}, kCommandTimeout);
            if (!r.ok()) std::cerr << "gmdemd: scancel --name=" << name << ": " << one_line(r.err) << "\n";
            cancel_sent = r.ok();
        }
        if (!fresh || !snap.ok) continue;  // nothing new, or the controller did not answer: wait
        const auto it = snap.by_name.find(name);
        const std::vector<SlurmJob> runs = it == snap.by_name.end() ? std::vector<SlurmJob>{} : it->second;
        bool live = false;
        for (const auto& r : runs) live = live || is_live_state(r.state);
        if (live) {
            polls_without_it = 0;
            if (!runs.empty()) report.resources["slurm_job_id"] = runs.back().id;
            continue;
        }
        if (cancel_sent) return finish(WorkerEnd::Cancelled);
        if (fs::exists(task.paths.run_dir / wf::kProblem)) return finish(WorkerEnd::Finished);
        // Ended without a result or a word: what Slurm knows of the last run decides.
        std::optional<FinishedRecord> last;
        if (!runs.empty()) {
            last = FinishedRecord{runs.back().id, runs.back().state, ""};
        } else if (++polls_without_it >= 3) {
            last = finished_record(name);
        } else {
            continue;
        }
        if (a_worker_holds_the_lock(task.paths)) continue;  // a twin still runs, whatever Slurm says
        if (!last)
            return finish(WorkerEnd::Lost, problem("lost", "Slurm lost the job", "Slurm lost " + name));
        const std::string detail = "the Slurm job " + last->id + " (" + name + ") ended " + last->state;
        if (last->state == "TIMEOUT")
            return finish(WorkerEnd::Failed, problem("time-limit", "The job ran past its time limit",
                                                     detail + ": Slurm's time limit"));
        if (last->state == "OUT_OF_MEMORY")
            return finish(WorkerEnd::Failed, problem("memory-limit", "The job ran out of memory", detail));
        if (last->state == "CANCELLED")
            return finish(WorkerEnd::Failed,
                          problem("slurm-cancelled", "The job was cancelled in Slurm",
                                  detail + " (scancel outside gmdem, or the administrator)"));
        if (last->state == "NODE_FAIL" || last->state == "BOOT_FAIL" || last->state == "PREEMPTED" ||
            last->state == "DEADLINE")
            return finish(WorkerEnd::Lost, problem("lost", "The job's node failed", detail));
        // FAILED or COMPLETED with no result and no problem: most often a twin that found the lock taken
        // (exit 75) after the run that held it vanished; the job runs again.
        std::string exit_code = last->exit_code;
        if (exit_code.empty())
            if (auto rec = finished_record(name)) exit_code = rec->exit_code;
        if (exit_code.rfind("75:", 0) == 0)
            return finish(WorkerEnd::Lost,
                          problem("lost", "The job's run was lost", detail + " (a twin run)"));
        std::string d = detail + (exit_code.empty() ? "" : ", exit code " + exit_code) + " without a result";
        if (const std::string line = last_log_line(task.paths); !line.empty())
            d += "; its last words: " + line;
        return finish(WorkerEnd::Failed, problem("worker-no-result", "The job failed", d));
    }
}

}  // namespace gmdem::server
