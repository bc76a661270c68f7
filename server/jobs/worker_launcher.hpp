#pragma once
// How a job of a worker kind (tensile, puncture: JobKind::runs_in_worker) runs as a `gmdem worker` process:
// on this machine (local_worker_launcher.hpp) or as a Slurm job (slurm_launcher.hpp). JobLifecycle prepares
// the run folder, calls run() (or reattach() after a restart), then reads the result from the shared folder.
#include <atomic>
#include <functional>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/io/job_runner.hpp"
#include "server/jobs/worker_run.hpp"

namespace gmdem::server {

struct WorkerTask {
    std::string job_id, label;
    int attempt = 1;
    WorkerPaths paths;
};

struct WorkerWatch {
    const std::atomic<bool>* cancel =
        nullptr;  // set: stop the worker (a user's cancel, or the daemon stopping)
    const std::atomic<bool>* stopping = nullptr;           // set: the daemon is shutting down
    std::function<void(const io::Progress&)> on_progress;  // the worker's progress, as it reports it
    // The launcher's handle for this run (a Slurm job id), stored so a restarted daemon can re-attach.
    std::function<void(const std::string& handle)> on_submitted;
};

enum class WorkerEnd {
    Finished,   // the worker ended: the result or the worker's problem.json is in the shared folder
    Failed,     // it ended without saying why itself: report.problem says what happened (a signal, a limit)
    Cancelled,  // it stopped because watch.cancel was set
    Detached,   // it goes on without the daemon (a Slurm job while gmdemd stops): re-attach after the restart
    Lost,       // it vanished without a trace (a scheduler lost it): run it again, counting an attempt
};

struct WorkerReport {
    WorkerEnd end = WorkerEnd::Lost;
    nlohmann::json problem;                               // for Failed: {type, title, detail}
    nlohmann::json resources = nlohmann::json::object();  // what the launcher measured: max_rss_mb, ...
};

class WorkerLauncher {
  public:
    virtual ~WorkerLauncher() = default;
    virtual std::string name() const = 0;  // "local", "slurm": stored with the job
    // Starts the worker for a prepared run folder and returns when it has ended (or detached).
    virtual WorkerReport run(const WorkerTask& task, const WorkerWatch& watch) = 0;
    // A run this launcher started before the daemon restarted (handle as given to on_submitted): waits for
    // it as run() does. Launchers whose runs die with the daemon answer Lost.
    virtual WorkerReport reattach(const WorkerTask& task, const std::string& handle,
                                  const WorkerWatch& watch) {
        (void)task, (void)handle, (void)watch;
        return {};
    }
    // Runs outlive the daemon (so recovery re-attaches instead of requeueing).
    virtual bool runs_outlive_daemon() const { return false; }
    // The gmdem job ids with a run alive now (start-up: a run submitted just before a crash, whose handle
    // was never recorded, is re-attached rather than submitted again). Throws when it cannot tell.
    virtual std::set<std::string> live_job_ids() { return {}; }
};

}  // namespace gmdem::server
