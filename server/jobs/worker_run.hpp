#pragma once
// One attempt of a job as a `gmdem worker` process, seen from the daemon: the folders it uses, the command
// that starts it, and what it left behind (engine/io/worker_files.hpp is the file contract). Shared by every
// launcher (local processes, Slurm), so a job gives the same result whichever ran it.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/job_runner.hpp"

namespace gmdem::server {

struct WorkerPaths {
    std::filesystem::path run_dir;       // SHARED_DIR/runs/ID: job.json, progress.json, problem.json, logs
    std::filesystem::path artifact_dir;  // SHARED_DIR/artifacts/ID: appears whole when the worker commits
    std::filesystem::path job_file() const;
    std::filesystem::path log_file() const;  // the worker's stdout and stderr, every attempt appended
};

// What a worker left behind once it ended.
struct WorkerLeftovers {
    bool committed = false;                 // artifact_dir holds summary.json (and everything else)
    nlohmann::json summary, curve;          // when committed
    std::optional<nlohmann::json> problem;  // problem.json, when the worker reported a failure
};

// Prepares run_dir for a new attempt: job.json written, the previous attempt's progress and problem and any
// half-made staging folder beside artifact_dir removed. Throws std::runtime_error (disk full, permissions).
void prepare_worker_run(const WorkerPaths& paths, const nlohmann::json& engine_job);

WorkerLeftovers collect_worker_run(const WorkerPaths& paths);

// The last progress.json, when it is there and newer than `after_mtime` (updated to its time).
std::optional<io::Progress> read_worker_progress(const WorkerPaths& paths,
                                                 std::filesystem::file_time_type& after_mtime);

// The last line of the worker's log that says something, for a problem's detail ("" when none).
std::string last_log_line(const WorkerPaths& paths);

struct WorkerLimits {
    int threads = 1;
    std::size_t memory_mb = 0;  // 0: none
    double time_limit_s = 0;    // 0: none
};

// argv of the worker: BINARY worker RUN/job.json ARTIFACT_DIR --threads T [--memory-mb M] [--time-limit-s S]
std::vector<std::string> worker_command(const std::filesystem::path& binary, const WorkerPaths& paths,
                                        const WorkerLimits& limits);

// The gmdem binary beside this gmdemd (installed together), or in the build tree's engine/, or "gmdem"
// found on PATH; empty when none is found.
std::filesystem::path default_worker_binary();

}  // namespace gmdem::server
