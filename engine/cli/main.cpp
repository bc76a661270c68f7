// gmdem: the offline command line: validate a job, build its specimen, run it into a result folder.
#include <iostream>

#include <CLI/CLI.hpp>

#include "engine/cli/commands.hpp"
#include "engine/cli/job_input.hpp"

int main(int argc, char** argv) {
    CLI::App app{
        "gmdem: DEM simulation of HDPE geomembrane index tests (ASTM D6693 tensile, ASTM D4833 puncture).\n"
        "Exit codes: 0 ok, 1 the job failed while running, 2 bad input, 3 unreadable file."};
    app.require_subcommand(1);
    int exit_code = gmdem::cli::kExitOk;
    gmdem::cli::add_run_command(app, exit_code);
    gmdem::cli::add_validate_command(app, exit_code);
    gmdem::cli::add_specimen_command(app, exit_code);
    gmdem::cli::add_version_command(app, exit_code);
    gmdem::cli::add_sweep_command(app, exit_code);
    gmdem::cli::add_calibrate_command(app, exit_code);
    gmdem::cli::add_discrepancy_command(app, exit_code);
    gmdem::cli::add_worker_command(app, exit_code);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);  // prints help or the usage error
        return code == 0 ? gmdem::cli::kExitOk : gmdem::cli::kExitBadInput;
    }
    return exit_code;
}
