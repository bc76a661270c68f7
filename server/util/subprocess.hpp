#pragma once
// Runs a program (no shell) and captures what it prints, for the short client commands the Slurm launcher
// calls (sbatch, squeue, scancel, sacct). The child gets the daemon's environment with no signal blocked.
#include <chrono>
#include <string>
#include <vector>

namespace gmdem::server {

struct CommandResult {
    int exit_code = -1;  // -1: it could not be started or was killed at the timeout
    std::string out, err;
    bool timed_out = false;
    bool ok() const { return exit_code == 0; }
};

// argv[0] is looked up on PATH. At the timeout the program is killed (SIGKILL).
CommandResult run_command(const std::vector<std::string>& argv, std::chrono::milliseconds timeout);

}  // namespace gmdem::server
