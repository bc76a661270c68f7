#pragma once
// Rows of gmdem.sqlite as plain structs. Timestamps are RFC 3339 UTC strings ("" = not yet).
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace gmdem::server {

inline constexpr const char* kQueued = "queued";
inline constexpr const char* kRunning = "running";
inline constexpr const char* kSucceeded = "succeeded";
inline constexpr const char* kFailed = "failed";
inline constexpr const char* kCancelled = "cancelled";
bool is_terminal_status(const std::string& status);

struct JobRecord {
    std::int64_t created_seq = 0;
    std::string id, kind, label;
    int priority = 0;
    std::string status;
    nlohmann::json job;                  // the submitted body
    nlohmann::json resolved_parameters;  // the complete parameter set the job runs with
    std::string parameter_set;           // "" for inline parameters
    int parameter_set_revision = 0;      // 0 for inline parameters
    int attempts = 0, max_attempts = 3;  // runs that counted: started, less those the daemon interrupted
    int interruptions = 0;               // runs cut short by a daemon crash (not the job's fault)
    double progress_fraction = 0;
    std::int64_t progress_step = 0;
    std::string progress_message;
    double progress_eta_s = -1;  // estimated seconds left while running; < 0: not known yet
    std::string created_at, started_at, finished_at;
    std::string engine_version;
    nlohmann::json summary;  // null until succeeded
    nlohmann::json problem;  // null unless failed
    bool has_curve = false;
    std::string artifact_dir;
    bool cancel_requested = false;
    std::string parent_id;
    nlohmann::json
        resolved_dataset;       // {"inline": {...}, "resolved_from"?: {name, revision}}; null: no dataset
    std::string child_key;      // a child job's key among its parent's children ("" for top-level jobs)
    std::string runner;         // the launcher of the current attempt ("local", "slurm"; "" in-process)
    std::string runner_handle;  // its handle there (a pid, a Slurm job id)
};

// What POST /v1/jobs commits.
struct NewJob {
    std::string kind, label;
    int priority = 0;
    nlohmann::json job;
    nlohmann::json resolved_parameters;
    std::string parameter_set;
    int parameter_set_revision = 0;
    int max_attempts = 3;
    std::optional<std::string> idempotency_key;
    std::string request_hash;
    std::string parent_id;
    nlohmann::json resolved_dataset;  // null: the job names no dataset
    // With parent_id: the child's key among its parent's children. A job with the same parent and key already
    // stored is answered instead (InsertOutcome::Replayed, whatever its status), so nothing runs twice.
    std::string child_key;
};

// A revision of a revisioned document (server/revisioned/revisioned_resource.hpp) as its table holds it.
struct DocumentRecord {
    std::string name;
    int revision = 0;
    nlohmann::json columns;  // {COLUMN: value} of the resource's columns (JSON ones parsed)
    std::string created_at;
};

struct ParameterSetRecord {
    std::string name;
    int revision = 0;
    std::string description;
    nlohmann::json parameters;
    std::string created_at;
};

struct DatasetRecord {
    std::string name;
    int revision = 0;
    nlohmann::json document;  // the dataset as posted (null in list results)
    int test_count = 0;
    std::string created_at;
};

struct EventRecord {
    std::string job_id;
    std::int64_t seq = 0;
    std::string time, type;
    nlohmann::json data;
};

}  // namespace gmdem::server
