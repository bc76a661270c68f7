// gmdem run JOB.json --out DIR: one job in this process; write DIR/summary.json, curve.csv, job.json
// (resolved) and the engine's result.h5/.xdmf.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "engine/cli/commands.hpp"
#include "engine/cli/curve_csv.hpp"
#include "engine/cli/job_command.hpp"
#include "engine/io/job_runner.hpp"

namespace gmdem::cli {

namespace {

struct RunArgs : RunOptions {
    std::string job_file;
};

// Progress to stderr: at most one line per second unless the fraction moved by 5 %.
class ProgressPrinter {
  public:
    explicit ProgressPrinter(bool quiet) : quiet_(quiet) {}
    void operator()(const io::Progress& p) {
        if (quiet_) return;
        const auto now = std::chrono::steady_clock::now();
        if (printed_ && now - last_ < std::chrono::seconds(1) && p.fraction < last_fraction_ + 0.05) return;
        printed_ = true;
        last_ = now;
        last_fraction_ = p.fraction;
        std::fprintf(stderr, "gmdem: %5.1f%% step %llu %s\n", 100.0 * p.fraction,
                     static_cast<unsigned long long>(p.step), p.message.c_str());
        std::fflush(stderr);
    }

  private:
    bool quiet_;
    bool printed_ = false;
    double last_fraction_ = 0;
    std::chrono::steady_clock::time_point last_{};
};

JobCommand run_command() {
    JobCommand c;
    c.name = "run";
    c.what = "the job";
    c.run = [](JobCommandContext& ctx) {
        auto printer = std::make_shared<ProgressPrinter>(ctx.options.quiet);
        io::RunContext run;
        run.on_progress = [printer](const io::Progress& p) { (*printer)(p); };
        run.cancel = ctx.runner.cancel;
        run.artifact_dir = ctx.out_dir;
        run.threads = ctx.runner.threads;
        const io::RunOutcome outcome = io::run_job(ctx.job, run);
        std::ostringstream csv;
        write_curve_csv(outcome.curve, csv);
        JobCommandOutput out;
        out.files = {{"summary.json", outcome.summary.dump(2) + "\n"},
                     {"job.json", ctx.job.dump(2) + "\n"},
                     {"curve.csv", csv.str()}};
        out.print = [summary = outcome.summary] { std::cout << summary.dump(2) << "\n"; };
        return out;
    };
    return c;
}

}  // namespace

void add_run_command(CLI::App& app, int& exit_code) {
    auto args = std::make_shared<RunArgs>();
    auto* cmd = app.add_subcommand(
        "run",
        "Validate and run a job; write DIR/summary.json, curve.csv, job.json (resolved) and result.h5/.xdmf, "
        "all or nothing; print the summary JSON to stdout, progress to stderr");
    cmd->add_option("job", args->job_file, "job file (JSON)")->required();
    add_run_options(cmd, *args, "engine threads", "specimens");
    cmd->callback([args, &exit_code] { exit_code = run_job_command(run_command(), args->job_file, *args); });
}

}  // namespace gmdem::cli
