#pragma once
// Runs one tensile or puncture job in-process: the entry point the CLI (`gmdem run`) and the server's
// workers share. The job JSON must already be valid against schemas/job.schema.json and have its
// parameters resolved (see resolve_parameters below), so this layer never touches a store.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gmdem::io {

struct Progress {
    double fraction = 0;     // 0..1, best estimate of work done
    std::uint64_t step = 0;  // engine steps so far
    std::string message;     // short human-readable state, e.g. "loading, F=12.3 N"
};

struct RunContext {
    // Called at most a few times a second from the thread running the job.
    std::function<void(const Progress&)> on_progress;
    // Polled between steps; when it turns true the run stops within one check interval and throws
    // JobCancelled.
    const std::atomic<bool>* cancel = nullptr;
    // Where result.h5 / result.xdmf are written; created if missing. Empty: no artifacts are written.
    std::filesystem::path artifact_dir;
    int threads = 0;  // engine threads; 0 = the job's numerics.threads, or all cores
};

struct RunOutcome {
    nlohmann::json summary;              // the JSON summary (metrics, quasi-static check, provenance)
    nlohmann::json curve;                // {"columns": [...], "rows": [[...], ...]} recorded curve
    std::vector<std::string> artifacts;  // file names written into artifact_dir
};

// A job that cannot run or failed while running (bad numerics, instability). `what()` is the reason,
// one sentence naming the step and the likely cause where there is one.
struct JobError : std::runtime_error {
    using std::runtime_error::runtime_error;
};
struct JobCancelled : std::runtime_error {
    JobCancelled() : std::runtime_error("cancelled") {}
};

// job: a tensile or puncture job whose "parameters" member is an object {"inline": {...}} holding the
// complete, resolved parameter set (resolve_parameters produces that form).
RunOutcome run_job(const nlohmann::json& job, const RunContext& ctx);

// Fills the shared parameters' defaults where omitted (engine/core/shared_parameters.cpp); a law's own
// parameters stay as given.
nlohmann::json complete_parameters(const nlohmann::json& parameters);

}  // namespace gmdem::io
