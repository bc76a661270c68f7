#pragma once
// The files through which `gmdem worker` and gmdemd talk (docs/cluster.md). The daemon writes
// RUN_DIR/job.json; the worker replaces RUN_DIR/progress.json a few times a second and, when the job
// fails, writes RUN_DIR/problem.json; on success it commits ARTIFACT_DIR (summary.json, curve.json and
// the HDF5 + XDMF pair) with one rename, so a reader sees either no result or all of it.
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace gmdem::io::worker_files {

inline constexpr const char* kJob = "job.json";            // RUN_DIR: the engine job, parameters resolved
inline constexpr const char* kProgress = "progress.json";  // RUN_DIR: {fraction, step, message, ...}
inline constexpr const char* kProblem = "problem.json";    // RUN_DIR: {type, title, detail}, failures only
inline constexpr const char* kLock = "worker.lock";        // RUN_DIR: held (flock) while a worker runs
inline constexpr const char* kSummary = "summary.json";    // ARTIFACT_DIR
inline constexpr const char* kCurve = "curve.json";        // ARTIFACT_DIR: {"columns", "rows"}

// Worker exit codes beyond the CLI's (engine/cli/job_input.hpp): another worker holds this job's lock.
inline constexpr int kExitBusy = 75;

// Writes text to path through a sibling temporary file and a rename: readers see the old or the new
// file whole, never a part. Throws std::runtime_error naming the path and the reason.
void write_atomically(const std::filesystem::path& path, const std::string& text);

// The JSON document at path; nullopt when it is missing or does not parse.
std::optional<nlohmann::json> read_json(const std::filesystem::path& path);

// A result is committed when ARTIFACT_DIR holds its summary: the rename that made the folder appear
// carried every file with it.
bool result_committed(const std::filesystem::path& artifact_dir);

}  // namespace gmdem::io::worker_files
