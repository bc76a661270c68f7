#pragma once
// Options shared by the subcommands that run jobs into a result folder (run, sweep, calibrate).
#include <cstddef>
#include <string>

#include <CLI/CLI.hpp>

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
void add_run_options(CLI::App* cmd, RunOptions& o, const std::string& what_threads, const std::string& what_particles);

}  // namespace gmdem::cli
