#pragma once
// A job kind: what a "kind" value in a job body means to the server. Each kind is registered in one file
// (kind_tensile.cpp, kind_puncture.cpp, kind_sweep.cpp, kind_calibration.cpp, kind_discrepancy.cpp) and
// nothing else in the server switches on the kind's name.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/job_runner.hpp"
#include "server/store/records.hpp"

namespace gmdem::server {

using RunContext = gmdem::io::RunContext;
using RunOutcome = gmdem::io::RunOutcome;

class ChildJobs;  // server/jobs/child_jobs.hpp

// What a kind that runs child jobs gets besides the job and the context: its own row (id, priority, attempts)
// and the daemon's ChildJobs, to build a ChildJobRun whose runner() submits each child as an ordinary job.
struct ParentRun {
    const JobRecord& job;
    ChildJobs& children;
};

struct JobKind {
    std::string name;         // the "kind" value, e.g. "tensile"
    std::string schema_name;  // the JSON Schema its jobs validate against (schemas/<name>.schema.json)
    std::string description;
    // Runs one job; `job` has its parameters resolved into {"inline": {...}}. Throws io::JobError,
    // io::JobCancelled or anything else; the executor turns each into the job's final status.
    std::function<RunOutcome(const nlohmann::json& job, const RunContext& ctx)> run;
    // Optional, for kinds whose work is child jobs (sweep, calibration, discrepancy): when set and the daemon
    // has a ChildJobs service, the executor calls this instead of `run`, so every child is a job of its own
    // (parent_id = this job). `run` stays the in-process fallback (tests, a store without the service).
    std::function<RunOutcome(const nlohmann::json& job, const RunContext& ctx, const ParentRun& parent)>
        run_with_children = nullptr;
    // The kind is one simulation that `gmdem worker` runs (tensile, puncture): gmdemd runs it as a process of
    // its own through its WorkerLauncher (server/jobs/worker_launcher.hpp), never in the daemon. `run` stays
    // the in-process form (gmdemd --executor in-process, tests).
    bool runs_in_worker = false;
};

class KindRegistry {
  public:
    void add(JobKind kind);  // replaces a kind of the same name (tests register fakes this way)
    const JobKind* find(const std::string& name) const;
    std::vector<std::string> names() const;

  private:
    std::map<std::string, JobKind> kinds_;
};

// Registers every kind this build ships (kind_registry.cpp).
void register_builtin_kinds(KindRegistry& registry);
void register_tensile_kind(KindRegistry& registry);
void register_puncture_kind(KindRegistry& registry);
void register_sweep_kind(KindRegistry& registry);  // children as ordinary jobs, in parallel on the workers
void register_calibration_kind(KindRegistry& registry);  // the paper's procedure, children as ordinary jobs
void register_discrepancy_kind(KindRegistry& registry);  // measured data vs the model, DEM runs as child jobs

}  // namespace gmdem::server
