#pragma once
// The `gmdem` subcommands. Each add_*_command registers its subcommand and options on app; when the
// subcommand runs, its callback stores the process exit code (see job_input.hpp) in exit_code.
#include <CLI/CLI.hpp>

namespace gmdem::cli {

void add_run_command(CLI::App& app, int& exit_code);          // gmdem run JOB.json --out DIR
void add_validate_command(CLI::App& app, int& exit_code);     // gmdem validate JOB.json
void add_specimen_command(CLI::App& app, int& exit_code);     // gmdem specimen JOB.json
void add_version_command(CLI::App& app, int& exit_code);      // gmdem version
void add_sweep_command(CLI::App& app, int& exit_code);        // gmdem sweep SWEEP.json --out DIR
void add_calibrate_command(CLI::App& app, int& exit_code);    // gmdem calibrate CAL.json --out DIR
void add_discrepancy_command(CLI::App& app, int& exit_code);  // gmdem discrepancy JOB.json --out DIR
void add_worker_command(CLI::App& app, int& exit_code);       // gmdem worker RUN/job.json ARTIFACT_DIR

}  // namespace gmdem::cli
