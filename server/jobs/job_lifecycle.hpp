#pragma once
// The store-facing steps every executor performs: claim, report progress (throttled), finish.
// run_claimed_job() does one job from claim to final status, whatever runs it (thread pool or cluster node).
#include <atomic>
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>

#include "server/jobs/job_kind.hpp"
#include "server/store/store.hpp"
#include "server/util/metrics.hpp"

namespace gmdem::server {

struct LifecycleOptions {
    std::filesystem::path artifacts_root;  // DATA_DIR/artifacts; each job writes into artifacts_root/ID
    int threads_per_job = 1;
    std::chrono::milliseconds progress_interval{250};  // at most ~4 progress writes a second
};

class JobLifecycle {
  public:
    JobLifecycle(Store& store, const KindRegistry& kinds, Metrics* metrics, LifecycleOptions options);
    std::optional<JobRecord> claim();
    // Runs the claimed job to its end and records it. `cancel` is the job's flag; `stopping` tells a
    // cancellation caused by daemon shutdown (requeue) from one the user asked for (cancelled).
    void run_claimed_job(const JobRecord& job, std::atomic<bool>& cancel, const std::atomic<bool>& stopping);
    // The job as the engine gets it: parameters replaced by {"inline": resolved}, a dataset by its
    // resolved form {"inline": {...}, "resolved_from"?: {name, revision}}.
    static nlohmann::json engine_job(const JobRecord& job);
    // Kinds with run_with_children submit their children through this service (main sets it; without it
    // they run their children in-process).
    void set_child_jobs(ChildJobs* children) { children_ = children; }

  private:
    void finish_failed(const JobRecord& job, const std::string& type, const std::string& title,
                       const std::string& detail);
    Store& store_;
    const KindRegistry& kinds_;
    Metrics* metrics_;
    LifecycleOptions options_;
    ChildJobs* children_ = nullptr;
};

}  // namespace gmdem::server
