#pragma once
// How claimed jobs get run. The API and the store talk to this interface only: the local thread pool
// implements it now; a Slurm executor (sbatch a `gmdemd worker JOB_ID`, poll squeue) can implement it
// later with the same JobLifecycle calls, touching neither the API nor the store.
#include <chrono>
#include <cstddef>
#include <string>

namespace gmdem::server {

class Executor {
  public:
    virtual ~Executor() = default;
    virtual void start() = 0;
    // A job was queued: look for work now rather than at the next poll.
    virtual void wake() = 0;
    // cancel_requested was set on a running job: stop it at its next safe point.
    virtual void cancel(const std::string& job_id) = 0;
    // Stop claiming; running jobs stop at a safe point and return to the queue without using an attempt.
    // Returns false if some job had not stopped by the deadline (the caller requeues it in the store).
    virtual bool shutdown(std::chrono::steady_clock::time_point deadline) = 0;
    virtual std::size_t running_jobs() const = 0;
    // The running job job_id (a sweep, a calibration) now only waits for its child jobs: its worker slot goes
    // to them, so that children run even with one worker. Called once per job (later calls return false);
    // the slot is not given back to it. Default: not supported (false), the job keeps its slot.
    virtual bool lend_slot(const std::string& job_id) {
        (void)job_id;
        return false;
    }
};

}  // namespace gmdem::server
