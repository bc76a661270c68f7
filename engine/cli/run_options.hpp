#pragma once
// Options shared by the subcommands that run jobs into a result folder (run, sweep, calibrate).
#include <atomic>
#include <cstddef>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "engine/cli/staging_dir.hpp"
#include "engine/io/semantic_checks.hpp"

namespace gmdem::cli {

struct RunOptions {
    std::string out_dir;
    std::string schema_dir;
    int threads = 0;
    std::size_t max_particles = io::JobLimits{}.max_particles;
    bool force = false;
    bool quiet = false;
};

// --out/-o, --threads/-j, --schema-dir, --max-particles, --force, --quiet/-q on cmd, bound to o.
// what_threads / what_particles finish the help lines ("engine threads", "specimens" or "child specimens").
void add_run_options(CLI::App* cmd, RunOptions& o, const std::string& what_threads,
                     const std::string& what_particles);

// The result folder staged for --out: refuses an existing folder unless --force (exit 2) and reports one
// that cannot be created (exit 3); on failure returns null with exit_code set.
std::unique_ptr<StagingDir> open_out_dir(const RunOptions& o, int& exit_code);

// A flag SIGINT and SIGTERM set, cleared and armed by this call; runs poll it to stop at a safe point.
const std::atomic<bool>* arm_interrupt_flag();

}  // namespace gmdem::cli
