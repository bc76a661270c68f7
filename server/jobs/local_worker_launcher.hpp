#pragma once
// Workers as child processes of gmdemd on this machine. Each runs in its own process group with the daemon's
// environment; stdout and stderr go to RUN_DIR/worker.log. Supervision, every 100 ms: exit status and
// signal, progress.json, the cancel flag (SIGTERM, then SIGKILL after the grace period) and the wall-time
// limit (the worker stops itself at the limit; the daemon kills it a grace period later). The memory limit
// is the worker's own RLIMIT_AS (gmdem worker --memory-mb), so it can name the limit when it hits it. A
// worker dies with the daemon (PR_SET_PDEATHSIG), so after a crash its job is run again, not re-attached.
#include <chrono>
#include <filesystem>

#include "server/jobs/worker_launcher.hpp"

namespace gmdem::server {

struct LocalWorkerOptions {
    std::filesystem::path binary;  // the gmdem executable
    WorkerLimits limits;
    std::chrono::milliseconds cancel_grace{5000};  // SIGTERM, then SIGKILL after this long
    std::chrono::milliseconds poll_interval{100};
};

class LocalWorkerLauncher final : public WorkerLauncher {
  public:
    explicit LocalWorkerLauncher(LocalWorkerOptions options);
    std::string name() const override { return "local"; }
    WorkerReport run(const WorkerTask& task, const WorkerWatch& watch) override;

  private:
    LocalWorkerOptions options_;
};

// "SIGSEGV (segmentation fault)" for 11; "signal N" for one without a name.
std::string describe_signal(int sig);

}  // namespace gmdem::server
