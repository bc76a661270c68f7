#pragma once
// The store-facing steps every executor performs: claim, report progress (throttled), finish.
// run_claimed_job() does one job from claim to final status: a worker kind (tensile, puncture) as a process
// through the WorkerLauncher, any other kind (sweep, calibration, discrepancy: they wait for child jobs) in
// the daemon.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>

#include "server/jobs/job_kind.hpp"
#include "server/jobs/worker_launcher.hpp"
#include "server/store/store.hpp"
#include "server/util/metrics.hpp"

namespace gmdem::server {

struct LifecycleOptions {
    std::filesystem::path
        artifacts_root;  // SHARED_DIR/artifacts; each job's result goes to artifacts_root/ID
    int threads_per_job = 1;
    std::chrono::milliseconds progress_interval{250};  // at most ~4 progress writes a second
    // SHARED_DIR/runs; a worker job's run folder is runs_root/ID. Empty: artifacts_root/../runs.
    std::filesystem::path runs_root;
    // Runs worker kinds as processes; null: in this process (gmdemd --executor in-process, tests).
    WorkerLauncher* launcher = nullptr;
};

class JobLifecycle {
  public:
    JobLifecycle(Store& store, const KindRegistry& kinds, Metrics* metrics, LifecycleOptions options);
    std::optional<JobRecord> claim();
    // Runs the claimed job to its end and records it. `cancel` is the job's flag; `stopping` tells a
    // cancellation caused by daemon shutdown (requeue) from one the user asked for (cancelled).
    void run_claimed_job(const JobRecord& job, std::atomic<bool>& cancel, const std::atomic<bool>& stopping);
    // A job left running by an earlier daemon whose run outlives it (WorkerLauncher::runs_outlive_daemon):
    // waits for that run as run_claimed_job would have.
    void reattach_job(const JobRecord& job, std::atomic<bool>& cancel, const std::atomic<bool>& stopping);
    // Start-up: a worker job left running whose result the worker had committed is finished from it (nothing
    // runs twice). Returns true when it finished the job.
    bool finish_from_committed_result(const JobRecord& job);
    // The job as the engine gets it: parameters replaced by {"inline": resolved}, a dataset by its
    // resolved form {"inline": {...}, "resolved_from"?: {name, revision}}.
    static nlohmann::json engine_job(const JobRecord& job);
    // Kinds with run_with_children submit their children through this service (main sets it; without it
    // they run their children in-process).
    void set_child_jobs(ChildJobs* children) { children_ = children; }
    WorkerLauncher* launcher() const { return options_.launcher; }
    WorkerPaths worker_paths(const std::string& job_id) const;

  private:
    class ProgressRecorder;
    void run_in_worker(const JobRecord& job, std::atomic<bool>& cancel, const std::atomic<bool>& stopping,
                       bool reattach);
    void run_in_process(const JobRecord& job, const JobKind& kind, std::atomic<bool>& cancel,
                        const std::atomic<bool>& stopping);
    void finish_failed(const JobRecord& job, const std::string& type, const std::string& title,
                       const std::string& detail);
    void finish_failed(const JobRecord& job, nlohmann::json problem);
    // finish_job until the store takes it (a full disk, a locked database): the job's end is never left
    // unrecorded while the daemon runs; if it stops first, recovery finds the result at the next start.
    void finish_durably(const JobRecord& job, const JobFinish& finish, const std::atomic<bool>* stopping);
    void observe_duration(const JobRecord& job);
    Store& store_;
    const KindRegistry& kinds_;
    Metrics* metrics_;
    LifecycleOptions options_;
    ChildJobs* children_ = nullptr;
};

}  // namespace gmdem::server
