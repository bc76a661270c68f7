#include "engine/cli/run_options.hpp"

namespace gmdem::cli {

void add_run_options(CLI::App* cmd, RunOptions& o, const std::string& what_threads, const std::string& what_particles) {
    cmd->add_option("--out,-o", o.out_dir, "result folder (must not exist unless --force)")->required();
    cmd->add_option("--threads,-j", o.threads, what_threads + " (0: the job's numerics.threads, or all cores)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--schema-dir", o.schema_dir,
                    "folder of *.schema.json and parameter-sets/ (default: $GMDEM_SCHEMA_DIR or the installed one)");
    cmd->add_option("--max-particles", o.max_particles, "refuse " + what_particles + " estimated above this many spheres")
        ->check(CLI::PositiveNumber);
    cmd->add_flag("--force", o.force, "replace DIR if it exists");
    cmd->add_flag("--quiet,-q", o.quiet, "no progress lines");
}

}  // namespace gmdem::cli
