#pragma once
// Sweep, calibration and discrepancy children as ordinary jobs: rows of the jobs table with parent_id = the
// parent, each with its own status, progress, result, curve and artifacts (GET /v1/jobs?parent_id=ID lists
// them).
//
// ChildJobs is the daemon's service (one per gmdemd): the store, the executor, and how many children of one
// parent may run at once (the worker count). ChildJobRun is one parent's run: its runner() is the
// analysis::ChildRunner the engine's run_sweep / run_calibration call. For each child it
//   - derives the child's key from the child job itself (a hash of its JSON, plus an occurrence number for a
//     repeated identical child), so a parent that runs again after a crash or a restart finds the children it
//     submitted before: a succeeded one is not run again (its stored summary is returned), a failed one fails
//     again with its stored reason, a queued or running one is waited for;
//   - inserts the child (priority of the parent) and wakes the executor;
//   - lends the parent's worker slot to the children the first time it waits (Executor::lend_slot), so a
//     sweep finishes with --workers 1;
//   - polls the child until it ends (every poll interval; the parent's cancel flag, and the store's
//     cancel_requested each second): succeeded -> its summary; failed -> io::JobError with the child's reason
//     (that child fails alone); cancelled -> io::JobCancelled when the parent is being cancelled or stopped,
//     else io::JobError ("child job X was cancelled").
// Cancelling the parent cancels its children in the store (Store::request_cancel cascades); a daemon shutdown
// requeues both, and the parent finds its children again when it runs.
#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/analysis/child_preparation.hpp"
#include "engine/analysis/child_runner.hpp"
#include "engine/analysis/test_simulation.hpp"
#include "server/jobs/executor.hpp"
#include "server/jobs/job_validation.hpp"
#include "server/store/store.hpp"

namespace gmdem::server {

class ChildJobs {
  public:
    ChildJobs(Store& store, const JobValidator& validator, int parallelism,
              std::chrono::milliseconds poll_interval = std::chrono::milliseconds(100));
    void set_executor(Executor* executor) { executor_ = executor; }  // main: after the executor exists
    Store& store() { return store_; }
    Executor* executor() const { return executor_; }
    // Children of one parent running at once (sweeps): the worker count, at least 1.
    int parallelism() const { return parallelism_; }
    std::chrono::milliseconds poll_interval() const { return poll_interval_; }
    // Validates and resolves a child as POST /v1/jobs would: schema, semantic checks (the daemon's particle
    // limit), parameter sets from the store. Throws io::JobError listing the errors.
    analysis::ChildPreparer preparer() const;
    // Cancels the unfinished descendants of parent_id (a parent that ended with children left over).
    void cancel_children(const std::string& parent_id);

  private:
    Store& store_;
    const JobValidator& validator_;
    Executor* executor_ = nullptr;
    int parallelism_;
    std::chrono::milliseconds poll_interval_;
};

class ChildJobRun {
  public:
    // progress (may be empty): (child label, fraction of that child done) while a child runs; called from the
    // runner's threads, so it must be thread-safe.
    using ChildProgressFn = std::function<void(const std::string& label, double fraction)>;
    ChildJobRun(ChildJobs& jobs, const JobRecord& parent, const std::atomic<bool>* cancel,
                ChildProgressFn progress = {});
    // The ChildRunner for the engine; valid while this object lives. Thread-safe (parallel sweeps).
    analysis::ChildRunner runner();
    // The same with each child's recorded curve (the discrepancy analysis compares curves).
    analysis::CurveRunner curve_runner();
    // The job id of the child the runner ran for label ("" if none).
    std::string child_id(const std::string& label) const;
    // Children found finished from an earlier run of the parent (not run again).
    int reused() const;

  private:
    // Submits (or finds) the child and waits for it; returns its succeeded row.
    JobRecord run_child(const nlohmann::json& job, const std::string& label);
    bool parent_cancelled();
    ChildJobs& jobs_;
    JobRecord parent_;
    const std::atomic<bool>* cancel_;
    ChildProgressFn progress_;
    mutable std::mutex mutex_;
    std::map<std::string, int> occurrences_;  // key stem -> children with that stem so far
    std::map<std::string, std::string> ids_;  // label -> child job id
    int reused_ = 0;
    std::atomic<bool> lent_{false};
    std::atomic<bool> store_cancelled_{false};
};

}  // namespace gmdem::server
