#pragma once
// Starts the real gmdemd (fork/exec, no shell) on a free loopback port with a data dir, waits for
// /v1/health, and stops it with a signal. stderr goes to DATA_DIR/gmdemd.log.
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "http_client.hpp"
#include "test_app.hpp"

namespace gmdem::test {

inline unsigned short free_port() {
    int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = 0;
    ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    socklen_t len = sizeof addr;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
    ::close(fd);
    return ntohs(addr.sin_port);
}

class Daemon {
  public:
    Daemon(std::filesystem::path data_dir, std::vector<std::string> extra_args = {})
        : data_dir_(std::move(data_dir)), extra_(std::move(extra_args)), port_(free_port()) {}
    ~Daemon() {
        if (pid_ > 0) {
            ::kill(pid_, SIGKILL);
            ::waitpid(pid_, nullptr, 0);
        }
    }

    void start() {
        std::filesystem::create_directories(data_dir_);
        std::vector<std::string> args = {std::string(GMDEM_BINARY_DIR) + "/server/gmdemd",
                                         "--listen",
                                         "127.0.0.1:" + std::to_string(port_),
                                         "--data-dir",
                                         data_dir_.string(),
                                         "--schema-dir",
                                         std::string(GMDEM_SOURCE_DIR) + "/schemas"};
        args.insert(args.end(), extra_.begin(), extra_.end());
        const std::string log = (data_dir_ / "gmdemd.log").string();
        pid_ = ::fork();
        if (pid_ == 0) {
            int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
            if (fd >= 0) ::dup2(fd, 2);
            if (fd_limit_ > 0) {
                const rlimit lim{fd_limit_, fd_limit_};
                ::setrlimit(RLIMIT_NOFILE, &lim);
            }
            std::vector<char*> argv;
            for (auto& a : args) argv.push_back(a.data());
            argv.push_back(nullptr);
            ::execv(argv[0], argv.data());
            ::_exit(127);
        }
    }

    bool wait_healthy(std::chrono::seconds limit = std::chrono::seconds(20)) const {
        const auto end = std::chrono::steady_clock::now() + limit;
        while (std::chrono::steady_clock::now() < end) {
            try {
                if (client().request("GET", "/v1/health").status == 200) return true;
            } catch (const std::exception&) {
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        return false;
    }

    void signal(int sig) const { ::kill(pid_, sig); }
    // RLIMIT_NOFILE of the daemon started next (0: inherit the test's).
    void set_fd_limit(rlim_t limit) { fd_limit_ = limit; }
    pid_t pid() const { return pid_; }

    // CPU time (user + system) the daemon has used so far, from /proc/PID/stat; -1 if unreadable.
    double cpu_seconds() const {
        std::ifstream in("/proc/" + std::to_string(pid_) + "/stat");
        std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        const auto close = text.rfind(')');  // the command name may hold spaces
        if (close == std::string::npos) return -1;
        std::istringstream fields(text.substr(close + 2));
        std::string f;
        double ticks = 0;
        for (int i = 3; i <= 15 && fields >> f; ++i)
            if (i == 14 || i == 15) ticks += std::stod(f);  // utime, stime
        return ticks / static_cast<double>(::sysconf(_SC_CLK_TCK));
    }

    std::string log_text() const {
        std::ifstream in(data_dir_ / "gmdemd.log");
        return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    }

    // Exit status after a signal was sent, or -1 if it did not exit within limit.
    int wait_exit(std::chrono::milliseconds limit) {
        const auto end = std::chrono::steady_clock::now() + limit;
        while (std::chrono::steady_clock::now() < end) {
            int status = 0;
            if (::waitpid(pid_, &status, WNOHANG) == pid_) {
                pid_ = -1;
                return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        return -1;
    }

    HttpClient client(std::string token = "") const { return HttpClient(port_, std::move(token)); }
    unsigned short port() const { return port_; }
    const std::filesystem::path& data_dir() const { return data_dir_; }

  private:
    std::filesystem::path data_dir_;
    std::vector<std::string> extra_;
    unsigned short port_;
    pid_t pid_ = -1;
    rlim_t fd_limit_ = 0;
};

// How much longer a job takes in this build than in Release: GMDEM_TEST_TIME_SCALE (make test-asan sets it,
// since an -O0 sanitized engine runs ~20x slower); 1 when unset. Only waits for a job's end are scaled.
inline double test_time_scale() {
    const char* v = std::getenv("GMDEM_TEST_TIME_SCALE");
    const double s = v ? std::atof(v) : 1.0;
    return s >= 1.0 ? s : 1.0;
}

// Polls GET /v1/jobs/{id} until its status is one of `want` (comma-separated) or the limit (times
// test_time_scale()) passes.
inline nlohmann::json wait_status(const HttpClient& c, const std::string& id, const std::string& want,
                                  std::chrono::seconds limit = std::chrono::seconds(120)) {
    const auto end =
        std::chrono::steady_clock::now() +
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(limit * test_time_scale());
    nlohmann::json job;
    while (std::chrono::steady_clock::now() < end) {
        job = c.request("GET", "/v1/jobs/" + id).json();
        const std::string s = job.value("status", "");
        if (("," + want + ",").find("," + s + ",") != std::string::npos) return job;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return job;
}

// A daemon on a free port with its own temporary data dir, started and healthy for one test, drained with
// SIGTERM and removed afterwards.
struct DaemonFixture {
    std::filesystem::path dir;
    Daemon daemon;
    explicit DaemonFixture(std::vector<std::string> args = {"--workers", "1"},
                           const std::string& prefix = "gmdem-daemon")
        : dir(temp_dir(prefix)), daemon(dir, std::move(args)) {
        daemon.start();
        EXPECT_TRUE(daemon.wait_healthy());
    }
    ~DaemonFixture() {
        daemon.signal(SIGTERM);
        daemon.wait_exit(std::chrono::seconds(10));
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
    }
};

}  // namespace gmdem::test
