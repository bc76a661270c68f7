#include "server/jobs/local_worker_launcher.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <thread>
#include <vector>

#include "server/util/clock.hpp"

extern char** environ;

namespace gmdem::server {

namespace {

using Clock = std::chrono::steady_clock;

nlohmann::json problem(const std::string& type, const std::string& title, const std::string& detail) {
    return {{"type", "urn:gmdem:problem:" + type}, {"title", title}, {"detail", detail}};
}

// fork + exec with nothing but async-signal-safe calls in the child. Returns the pid, or -1 with errno.
pid_t spawn_worker(const std::vector<std::string>& args, const std::filesystem::path& log) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (log_fd < 0) return -1;
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::setpgid(0, 0);  // the daemon's terminal signals are the daemon's, not its workers'
        ::prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (::getppid() != parent) ::_exit(127);  // the daemon died before prctl took effect
        const int null_fd = ::open("/dev/null", O_RDONLY);
        if (null_fd >= 0) ::dup2(null_fd, 0);
        ::dup2(log_fd, 1);
        ::dup2(log_fd, 2);
        ::syscall(SYS_close_range, 3U, ~0U, 0U);
        // The daemon blocks SIGTERM/SIGINT for sigwait and ignores SIGPIPE; both survive exec.
        sigset_t none;
        sigemptyset(&none);
        ::sigprocmask(SIG_SETMASK, &none, nullptr);
        ::signal(SIGPIPE, SIG_DFL);
        ::execve(argv[0], argv.data(), environ);
        static const char msg[] = "gmdemd: cannot execute the worker binary\n";
        [[maybe_unused]] auto n = ::write(2, msg, sizeof msg - 1);
        ::_exit(127);
    }
    const int err = errno;
    ::close(log_fd);
    errno = err;
    return pid;
}

void append_log_header(const std::filesystem::path& log, const WorkerTask& task,
                       const std::vector<std::string>& args) {
    std::ofstream out(log, std::ios::app);
    out << "=== " << now_rfc3339() << " job " << task.job_id << " attempt " << task.attempt << ":";
    for (const auto& a : args) out << " " << a;
    out << "\n";
}

}  // namespace

std::string describe_signal(int sig) {
    switch (sig) {
        case SIGSEGV:
            return "SIGSEGV (segmentation fault)";
        case SIGABRT:
            return "SIGABRT (abort)";
        case SIGKILL:
            return "SIGKILL";
        case SIGTERM:
            return "SIGTERM";
        case SIGBUS:
            return "SIGBUS (bus error)";
        case SIGFPE:
            return "SIGFPE (arithmetic error)";
        case SIGILL:
            return "SIGILL (illegal instruction)";
        default:
            return "signal " + std::to_string(sig);
    }
}

LocalWorkerLauncher::LocalWorkerLauncher(LocalWorkerOptions options) : options_(std::move(options)) {}

WorkerReport LocalWorkerLauncher::run(const WorkerTask& task, const WorkerWatch& watch) {
    const auto args = worker_command(options_.binary, task.paths, options_.limits);
    append_log_header(task.paths.log_file(), task, args);
    const auto started = Clock::now();
    const pid_t pid = spawn_worker(args, task.paths.log_file());
    WorkerReport report;
    if (pid < 0) {
        // fork fails for want of processes or memory: the job did nothing wrong, so it runs again later.
        report.end = WorkerEnd::Lost;
        report.problem = problem("worker-start", "The worker could not be started",
                                 std::string("fork: ") + std::strerror(errno));
        return report;
    }
    if (watch.on_submitted) watch.on_submitted("pid:" + std::to_string(pid));
    std::optional<Clock::time_point> term_sent;
    bool kill_sent = false, timed_out = false, cancelled = false;
    std::filesystem::file_time_type progress_mtime{};
    const auto time_limit = std::chrono::duration<double>(options_.limits.time_limit_s);
    // The worker stops itself at its limit; this is the backstop for one that does not.
    const auto hard_limit = time_limit + options_.cancel_grace;
    int status = 0;
    rusage usage{};
    for (;;) {
        const pid_t r = ::wait4(pid, &status, WNOHANG, &usage);
        if (r == pid) break;
        if (r < 0 && errno != EINTR) {
            report.end = WorkerEnd::Failed;
            report.problem = problem("worker-lost", "The worker process was lost",
                                     std::string("wait4: ") + std::strerror(errno));
            return report;
        }
        if (watch.on_progress)
            if (auto p = read_worker_progress(task.paths, progress_mtime)) watch.on_progress(*p);
        const auto now = Clock::now();
        if (!term_sent && watch.cancel && watch.cancel->load()) {
            cancelled = true;
            ::kill(pid, SIGTERM);
            term_sent = now;
        }
        if (!term_sent && options_.limits.time_limit_s > 0 && now - started > hard_limit) {
            timed_out = true;
            ::kill(pid, SIGTERM);
            term_sent = now;
        }
        if (term_sent && !kill_sent && now - *term_sent > options_.cancel_grace) {
            ::kill(pid, SIGKILL);
            kill_sent = true;
        }
        std::this_thread::sleep_for(options_.poll_interval);
    }
    if (watch.on_progress)
        if (auto p = read_worker_progress(task.paths, progress_mtime)) watch.on_progress(*p);
    const double wall_s = std::chrono::duration<double>(Clock::now() - started).count();
    report.resources = {
        {"max_rss_mb", static_cast<double>(usage.ru_maxrss) / 1024.0},
        {"cpu_seconds", static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                            1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec)},
        {"wall_seconds", wall_s},
        {"launcher", "local"}};
    if (timed_out) {
        report.end = WorkerEnd::Failed;
        report.problem = problem("time-limit", "The job ran past its time limit",
                                 "killed after " + std::to_string(static_cast<long>(wall_s)) +
                                     " s; the wall-time limit for a job is " +
                                     std::to_string(static_cast<long>(options_.limits.time_limit_s)) +
                                     " s (gmdemd --job-timeout)");
        return report;
    }
    if (cancelled) {
        report.end = WorkerEnd::Cancelled;
        return report;
    }
    if (WIFSIGNALED(status)) {
        const int sig = WTERMSIG(status);
        std::string detail = "the worker process was killed by " + describe_signal(sig);
        if (options_.limits.memory_mb > 0 && (sig == SIGKILL || sig == SIGABRT || sig == SIGSEGV))
            detail += " (its memory limit is " + std::to_string(options_.limits.memory_mb) +
                      " MB, gmdemd --job-memory-mb; peak resident " +
                      std::to_string(static_cast<long>(usage.ru_maxrss / 1024)) + " MB)";
        if (const std::string line = last_log_line(task.paths); !line.empty())
            detail += "; its last words: " + line;
        report.end = WorkerEnd::Failed;
        report.problem = problem("worker-crashed", "The worker process crashed", detail);
        report.problem["signal"] = sig;
        return report;
    }
    const int code = WEXITSTATUS(status);
    if (code == 75) {  // another worker holds the job's lock: an orphan of an earlier daemon, still dying
        report.end = WorkerEnd::Lost;
        return report;
    }
    if (code == 127) {
        report.end = WorkerEnd::Failed;
        report.problem = problem("worker-start", "The worker could not be started",
                                 "cannot execute " + options_.binary.string() + " (gmdemd --worker-binary)");
        return report;
    }
    report.end = WorkerEnd::Finished;
    report.resources["exit_code"] = code;
    return report;
}

}  // namespace gmdem::server
