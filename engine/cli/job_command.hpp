#pragma once
// The steps every subcommand that runs a job into a result folder shares (run, sweep, calibrate,
// discrepancy), in order: read and check the job file (exit 2, 3), the job's kind, the command's own
// checks before any run (exit 2), the result folder (exit 2, 3), the run with SIGINT/SIGTERM armed
// (exit 130 cancelled, 1 failed), the files written all or nothing (exit 1), then stdout. A command is
// its JobCommand: what it checks, how it runs and what it writes.
#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/analysis/child_preparation.hpp"
#include "engine/analysis/child_runner.hpp"
#include "engine/cli/run_options.hpp"
#include "engine/io/schema_validator.hpp"

namespace gmdem::cli {

// What a command's check and run get.
struct JobCommandContext {
    const RunOptions& options;
    const std::string& file;  // the job file as given: every error line starts with it
    nlohmann::json job;       // valid; "parameters" resolved when JobCommand::resolve_parameters
    std::filesystem::path schema_dir;
    const io::SchemaRegistry& registry;
    analysis::ChildPreparer prepare;          // children against SCHEMA_DIR/parameter-sets/
    analysis::InProcessRunnerOptions runner;  // --threads and the interrupt flag (set before run)
    std::filesystem::path out_dir;            // the staged result folder (set before run)
};

// What a run produced: written into the result folder, then printed.
struct JobCommandOutput {
    std::vector<std::pair<std::string, std::string>> files;  // name in the folder, contents
    std::function<void()> print;                             // stdout; may be empty
    int exit_code = 0;    // non-zero: the run counts as failed although its files are written
    std::string failure;  // with exit_code: one line on stderr after the output ("FILE: failure")
};

struct JobCommand {
    std::string name;                // "sweep": in "gmdem sweep takes a job of kind ..."
    std::string kind;                // "sweep": the job's kind must be this; "" = any
    std::string what;                // "the sweep": in "FILE: the sweep failed: ..."
    bool resolve_parameters = true;  // false: the command resolves its children's
    // Bad input found before any run, one line each without the file name; may complete ctx.job (a
    // dataset resolved). Empty: nothing to check.
    std::function<std::vector<std::string>(JobCommandContext& ctx)> check;
    // The run. Throws io::JobCancelled (exit 130), io::JobError or another exception (exit 1).
    std::function<JobCommandOutput(JobCommandContext& ctx)> run;
};

// Runs the command's steps on the job file; returns the exit code (job_input.hpp).
int run_job_command(const JobCommand& command, const std::string& file, const RunOptions& options);

}  // namespace gmdem::cli
