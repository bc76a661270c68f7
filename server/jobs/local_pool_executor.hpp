#pragma once
// The daemon's executor: N slots, each a thread that claims one job at a time and runs it through
// JobLifecycle (a worker kind as a process of its own through the lifecycle's WorkerLauncher, on this machine
// or on Slurm; a parent kind in the daemon, waiting for its children). A job that only waits for its children
// (a sweep, a calibration) lends its slot (lend_slot): another thread, started when none is idle, takes the
// slot, so at most N jobs run at once and a parent never blocks its own children.
#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "server/jobs/executor.hpp"
#include "server/jobs/job_lifecycle.hpp"

namespace gmdem::server {

class LocalPoolExecutor final : public Executor {
  public:
    LocalPoolExecutor(JobLifecycle& lifecycle, int workers,
                      std::chrono::milliseconds poll_interval = std::chrono::milliseconds(500));
    ~LocalPoolExecutor() override;
    void start() override;
    void wake() override;
    void cancel(const std::string& job_id) override;
    bool shutdown(std::chrono::steady_clock::time_point deadline) override;
    std::size_t running_jobs() const override;
    bool lend_slot(const std::string& job_id) override;
    // Jobs an earlier daemon left running whose runs outlive it (Slurm jobs): call before start(); the slots
    // take them before claiming new ones, re-attaching through JobLifecycle::reattach_job.
    void adopt(std::vector<JobRecord> jobs);
    // Ids of the jobs the workers run now (shutdown requeues these if they do not stop in time).
    std::vector<std::string> running_ids() const;
    std::size_t threads()
        const;  // worker threads started so far (workers + one per slot lent while all were busy)

  private:
    struct Running {
        std::shared_ptr<std::atomic<bool>> cancel;
        bool lent = false;  // the job gave its slot to its children
    };
    void worker_loop();
    void spawn_locked();
    JobLifecycle& lifecycle_;
    int workers_;
    std::chrono::milliseconds poll_interval_;
    std::vector<std::thread> threads_;
    std::atomic<bool> stopping_{false};
    mutable std::mutex mutex_;
    std::condition_variable cv_, done_cv_;
    std::uint64_t wake_generation_ = 0;
    int active_workers_ = 0;  // threads in worker_loop
    int slots_in_use_ = 0;    // jobs (or claims in progress) holding a slot; at most workers_
    int busy_threads_ = 0;    // threads claiming or running a job (a parent that lent its slot included)
    std::map<std::string, Running> running_;
    std::vector<JobRecord> to_adopt_;
};

}  // namespace gmdem::server
