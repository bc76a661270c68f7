#pragma once
// Workers as Slurm batch jobs: each run is one `sbatch` of the worker command, named gmdem-JOB_ID (and
// commented gmdem:JOB_ID:ATTEMPT); the run folder and the result live on a filesystem the compute nodes
// share. One monitor thread asks `squeue` about this user's jobs every poll interval, for every run at once;
// a run is matched by its name, never by its Slurm id alone (a controller killed with -9 can lose a job
// submitted just before and give its id to another). Cancel is `scancel --name`. A run Slurm has forgotten is
// judged by the shared folder (result committed, or problem.json), then by `sacct` (the jobcomp record); one
// that left no trace anywhere is Lost and runs again (an attempt counted). The worker holds a lock and
// commits once, so a run that Slurm starts twice, or a resubmission beside a run still alive, does no harm.
// Runs outlive the daemon: after a restart it re-attaches to them by name.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "server/jobs/worker_launcher.hpp"

namespace gmdem::server {

struct SlurmOptions {
    std::filesystem::path binary;  // gmdem, as the compute nodes see it
    WorkerLimits limits;
    std::chrono::milliseconds cancel_grace{5000};
    std::string partition, account;       // sbatch --partition / --account ("" = the cluster's default)
    std::vector<std::string> extra_args;  // more sbatch arguments, as given
    int poll_interval_ms = 1000;          // squeue every this often while runs are watched
    std::chrono::seconds submit_retry_for{
        120};  // sbatch retried this long while the controller does not answer
};

class SlurmLauncher final : public WorkerLauncher {
  public:
    explicit SlurmLauncher(SlurmOptions options);
    ~SlurmLauncher() override;
    std::string name() const override { return "slurm"; }
    WorkerReport run(const WorkerTask& task, const WorkerWatch& watch) override;
    WorkerReport reattach(const WorkerTask& task, const std::string& handle,
                          const WorkerWatch& watch) override;
    bool runs_outlive_daemon() const override { return true; }
    std::set<std::string> live_job_ids() override;

    // The batch script for a run (RUN_DIR/job.sbatch): the worker command, and a problem.json naming the
    // signal when the worker dies of one.
    std::string batch_script(const WorkerTask& task) const;
    std::vector<std::string> sbatch_command(const WorkerTask& task) const;

  private:
    struct SlurmJob {
        std::string id, state, reason;
    };
    struct Snapshot {
        std::uint64_t generation = 0;
        bool ok = false;  // the last squeue answered
        std::string error;
        std::map<std::string, std::vector<SlurmJob>> by_name;
    };
    WorkerReport wait_for(const WorkerTask& task, const WorkerWatch& watch);
    Snapshot next_snapshot(std::uint64_t after, const WorkerWatch& watch);
    void monitor_loop();
    SlurmOptions options_;
    std::mutex mutex_;
    std::condition_variable cv_;
    Snapshot snapshot_;
    int watchers_ = 0;
    bool stop_ = false;
    std::thread monitor_;
};

// "gmdem-" + job id: the name every run of that job has in Slurm.
std::string slurm_job_name(const std::string& job_id);

}  // namespace gmdem::server
