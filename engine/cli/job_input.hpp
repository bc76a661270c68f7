#pragma once
// The `gmdem` CLI's input pipeline: read a job file, validate it against the schemas, run the semantic
// checks and resolve its parameters against schemas/parameter-sets/. Shared by run, validate, specimen.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/schema_validator.hpp"
#include "engine/io/semantic_checks.hpp"

namespace gmdem::cli {

// Exit codes of every subcommand.
enum ExitCode : int {
    kExitOk = 0,
    kExitJobFailed = 1,    // the job failed while running (JobError)
    kExitBadInput = 2,     // the job (or an option) is invalid: one line per error on stderr
    kExitUnreadable = 3,   // a file or the schema directory cannot be read
    kExitCancelled = 130,  // interrupted (SIGINT/SIGTERM)
};

struct InputOptions {
    std::filesystem::path schema_dir;  // empty: gmdem::io::default_schema_dir()
    io::JobLimits limits;
    bool resolve = true;  // resolve "parameters" (run, validate); specimen does not need them
};

struct PreparedJob {
    int exit_code = kExitOk;                  // kExitOk when job is usable
    nlohmann::json job;                       // the job, parameters resolved when resolve was asked for
    std::vector<io::ValidationError> errors;  // bad input (exit_code == kExitBadInput)
    std::string failure;                      // unreadable file / schemas (exit_code == kExitUnreadable)
    bool failure_is_the_file = true;          // false: the schemas failed, not the job file
};

PreparedJob prepare_job(const std::filesystem::path& job_file, const InputOptions& options);

// Prints a PreparedJob's errors (or failure) to stderr, one line each, prefixed with the file name as
// given: "job.json: /loading/numerical_speed_mm_s: must be > 0".
void print_input_errors(const std::string& file_label, const PreparedJob& prepared);

}  // namespace gmdem::cli
