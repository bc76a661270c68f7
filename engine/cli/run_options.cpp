#include "engine/cli/run_options.hpp"

#include <csignal>
#include <filesystem>
#include <iostream>

#include "engine/cli/job_input.hpp"

namespace gmdem::cli {

void add_run_options(CLI::App* cmd, RunOptions& o, const std::string& what_threads,
                     const std::string& what_particles) {
    cmd->add_option("--out,-o", o.out_dir, "result folder (must not exist unless --force)")->required();
    cmd->add_option("--threads,-j", o.threads,
                    what_threads + " (0: the job's numerics.threads, or all cores)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option(
        "--schema-dir", o.schema_dir,
        "folder of *.schema.json and parameter-sets/ (default: $GMDEM_SCHEMA_DIR or the installed one)");
    cmd->add_option("--max-particles", o.max_particles,
                    "refuse " + what_particles + " estimated above this many spheres")
        ->check(CLI::PositiveNumber);
    cmd->add_flag("--force", o.force, "replace DIR if it exists");
    cmd->add_flag("--quiet,-q", o.quiet, "no progress lines");
}

namespace {
std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) {
    g_interrupted.store(true);
}
}  // namespace

std::unique_ptr<StagingDir> open_out_dir(const RunOptions& o, int& exit_code) {
    std::error_code ec;
    if (std::filesystem::exists(o.out_dir, ec) && !o.force) {
        std::cerr << "gmdem: --out " << o.out_dir << ": already exists (use --force to replace it)\n";
        exit_code = kExitBadInput;
        return nullptr;
    }
    try {
        return std::make_unique<StagingDir>(o.out_dir);
    } catch (const std::exception& e) {
        std::cerr << "gmdem: --out " << o.out_dir << ": " << e.what() << "\n";
        exit_code = kExitUnreadable;
        return nullptr;
    }
}

const std::atomic<bool>* arm_interrupt_flag() {
    g_interrupted.store(false);
    std::signal(SIGINT, on_interrupt);
    std::signal(SIGTERM, on_interrupt);
    return &g_interrupted;
}

}  // namespace gmdem::cli
