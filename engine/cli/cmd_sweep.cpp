// gmdem sweep SWEEP.json --out DIR: run a sweep's children one after another in this process; write
// DIR/table.csv (one row per child) and DIR/result.json (the table, every child's job and summary).
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "engine/analysis/sweep.hpp"
#include "engine/analysis/table_csv.hpp"
#include "engine/cli/commands.hpp"
#include "engine/cli/job_command.hpp"
#include "engine/cli/job_input.hpp"

namespace gmdem::cli {

namespace {

struct SweepArgs : RunOptions {
    std::string file;
};

JobCommand sweep_command() {
    JobCommand c;
    c.name = c.kind = "sweep";
    c.what = "the sweep";
    c.resolve_parameters = false;  // each child is resolved after expansion
    c.check = [](JobCommandContext& ctx) -> std::vector<std::string> {
        try {
            (void)analysis::expand_sweep(ctx.job);
        } catch (const std::invalid_argument& e) {
            return {e.what()};
        }
        return {};
    };
    c.run = [](JobCommandContext& ctx) {
        analysis::SweepHooks hooks;
        hooks.on_child_done = [quiet = ctx.options.quiet](std::size_t done, std::size_t all,
                                                          const analysis::SweepChild& child,
                                                          const analysis::SweepChildOutcome& out) {
            if (quiet) return;
            std::fprintf(stderr, "gmdem: child %zu/%zu %s: %s\n", done, all,
                         out.succeeded ? "succeeded" : "failed",
                         out.succeeded ? child.label.c_str() : (child.label + ": " + out.error).c_str());
            std::fflush(stderr);
        };
        nlohmann::json result =
            analysis::run_sweep(ctx.job, ctx.prepare, analysis::in_process_child_runner(ctx.runner), hooks);
        result["sweep"] = ctx.job;
        std::ostringstream csv;
        analysis::write_table_csv(result["table"], csv);
        JobCommandOutput out;
        out.files = {{"table.csv", csv.str()}, {"result.json", result.dump(2) + "\n"}};
        out.print = [table = result["table"]] { std::cout << table.dump(2) << "\n"; };
        if (const auto failed = result["failed"].get<std::size_t>(); failed > 0) {
            out.exit_code = kExitJobFailed;
            out.failure = std::to_string(failed) + " of " + std::to_string(result["children"].size()) +
                          " children failed (see the table's error column)";
        }
        return out;
    };
    return c;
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
    cmd->callback([args, &exit_code] { exit_code = run_job_command(sweep_command(), args->file, *args); });
}

}  // namespace gmdem::cli
