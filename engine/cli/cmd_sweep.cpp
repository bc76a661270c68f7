// gmdem sweep SWEEP.json --out DIR: run a sweep's children one after another in this process; write
// DIR/table.csv (one row per child) and DIR/result.json (the table, every child's job and summary).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "engine/analysis/child_preparation.hpp"
#include "engine/analysis/child_runner.hpp"
#include "engine/analysis/sweep.hpp"
#include "engine/analysis/table_csv.hpp"
#include "engine/cli/commands.hpp"
#include "engine/cli/job_input.hpp"
#include "engine/cli/run_options.hpp"
#include "engine/cli/staging_dir.hpp"
#include "engine/io/parameter_resolution.hpp"

namespace gmdem::cli {

namespace {

struct SweepArgs : RunOptions {
    std::string file;
};

int run_sweep_command(const SweepArgs& args) {
    InputOptions options;
    options.schema_dir = args.schema_dir;
    options.limits.max_particles = args.max_particles;
    options.resolve = false;  // each child is resolved after expansion
    const PreparedJob prepared = prepare_job(args.file, options);
    if (prepared.exit_code != kExitOk) {
        print_input_errors(args.file, prepared);
        return prepared.exit_code;
    }
    if (prepared.job.value("kind", "") != "sweep") {
        std::cerr << args.file << ": /kind: gmdem sweep takes a job of kind \"sweep\"\n";
        return kExitBadInput;
    }
    const std::filesystem::path schema_dir =
        args.schema_dir.empty() ? io::default_schema_dir() : std::filesystem::path(args.schema_dir);
    const io::SchemaRegistry registry = io::SchemaRegistry::load(schema_dir);
    io::JobLimits limits;
    limits.max_particles = args.max_particles;
    const auto prepare = analysis::make_child_preparer(
        &registry, io::directory_parameter_sets(schema_dir / "parameter-sets", &registry), limits);
    try {
        (void)analysis::expand_sweep(prepared.job);
    } catch (const std::invalid_argument& e) {
        std::cerr << args.file << ": " << e.what() << "\n";
        return kExitBadInput;
    }
    int out_error = kExitOk;
    std::unique_ptr<StagingDir> staging = open_out_dir(args, out_error);
    if (!staging) return out_error;

    const std::atomic<bool>* interrupted = arm_interrupt_flag();
    analysis::InProcessRunnerOptions ro;
    ro.threads = args.threads;
    ro.cancel = interrupted;
    analysis::SweepHooks hooks;
    const bool quiet = args.quiet;
    hooks.on_child_done = [quiet](std::size_t done, std::size_t all, const analysis::SweepChild& child,
                                  const analysis::SweepChildOutcome& out) {
        if (quiet) return;
        std::fprintf(stderr, "gmdem: child %zu/%zu %s: %s\n", done, all,
                     out.succeeded ? "succeeded" : "failed",
                     out.succeeded ? child.label.c_str() : (child.label + ": " + out.error).c_str());
        std::fflush(stderr);
    };
    nlohmann::json result;
    try {
        result = analysis::run_sweep(prepared.job, prepare, analysis::in_process_child_runner(ro), hooks);
    } catch (const io::JobCancelled&) {
        std::cerr << args.file << ": cancelled; nothing written to " << args.out_dir << "\n";
        return kExitCancelled;
    } catch (const std::exception& e) {
        std::cerr << args.file << ": the sweep failed: " << e.what() << "\n";
        return kExitJobFailed;
    }
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    result["sweep"] = prepared.job;
    try {
        {
            std::ofstream csv(staging->path() / "table.csv", std::ios::binary);
            analysis::write_table_csv(result["table"], csv);
            if (!csv) throw std::runtime_error("cannot write table.csv");
        }
        {
            std::ofstream out(staging->path() / "result.json", std::ios::binary);
            out << result.dump(2) << "\n";
            if (!out) throw std::runtime_error("cannot write result.json");
        }
        staging->commit(args.force);
    } catch (const std::exception& e) {
        std::cerr << "gmdem: --out " << args.out_dir << ": writing the results failed: " << e.what() << "\n";
        return kExitJobFailed;
    }
    std::cout << result["table"].dump(2) << "\n";
    const auto failed = result["failed"].get<std::size_t>();
    if (failed > 0) {
        std::cerr << args.file << ": " << failed << " of " << result["children"].size()
                  << " children failed (see "
                  << "the table's error column)\n";
        return kExitJobFailed;
    }
    return kExitOk;
}

}  // namespace

void add_sweep_command(CLI::App& app, int& exit_code) {
    auto args = std::make_shared<SweepArgs>();
    auto* cmd = app.add_subcommand(
        "sweep",
        "Run a sweep job (a base job over a list or grid of overrides), children one after another; write "
        "DIR/table.csv and DIR/result.json, all or nothing. Exit 1 when any child failed (its row says why)");
    cmd->add_option("sweep", args->file, "sweep job file (JSON, kind \"sweep\")")->required();
    add_run_options(cmd, *args, "engine threads per child", "child specimens");
    cmd->callback([args, &exit_code] { exit_code = run_sweep_command(*args); });
}

}  // namespace gmdem::cli
