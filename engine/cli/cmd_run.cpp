#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "engine/cli/commands.hpp"
#include "engine/cli/curve_csv.hpp"
#include "engine/cli/job_input.hpp"
#include "engine/cli/run_options.hpp"
#include "engine/cli/staging_dir.hpp"
#include "engine/io/job_runner.hpp"

namespace gmdem::cli {

namespace {

struct RunArgs : RunOptions {
    std::string job_file;
};

void write_text(const std::filesystem::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw std::runtime_error("cannot write " + path.string());
}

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

int run(const RunArgs& args) {
    InputOptions options;
    options.schema_dir = args.schema_dir;
    options.limits.max_particles = args.max_particles;
    const PreparedJob prepared = prepare_job(args.job_file, options);
    if (prepared.exit_code != kExitOk) {
        print_input_errors(args.job_file, prepared);
        return prepared.exit_code;
    }
    int out_error = kExitOk;
    std::unique_ptr<StagingDir> staging = open_out_dir(args, out_error);
    if (!staging) return out_error;

    const std::atomic<bool>* interrupted = arm_interrupt_flag();
    auto printer = std::make_shared<ProgressPrinter>(args.quiet);
    io::RunContext ctx;
    ctx.on_progress = [printer](const io::Progress& p) { (*printer)(p); };
    ctx.cancel = interrupted;
    ctx.artifact_dir = staging->path();
    ctx.threads = args.threads;

    io::RunOutcome outcome;
    try {
        outcome = io::run_job(prepared.job, ctx);
    } catch (const io::JobCancelled&) {
        std::cerr << args.job_file << ": cancelled; nothing written to " << args.out_dir << "\n";
        return kExitCancelled;
    } catch (const io::JobError& e) {
        std::cerr << args.job_file << ": the job failed: " << e.what() << "\n";
        return kExitJobFailed;
    } catch (const std::exception& e) {
        std::cerr << args.job_file << ": the job failed (internal error): " << e.what() << "\n";
        return kExitJobFailed;
    }
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);

    try {
        write_text(staging->path() / "summary.json", outcome.summary.dump(2) + "\n");
        write_text(staging->path() / "job.json", prepared.job.dump(2) + "\n");
        std::ofstream csv(staging->path() / "curve.csv", std::ios::binary);
        write_curve_csv(outcome.curve, csv);
        csv.close();
        if (!csv) throw std::runtime_error("cannot write " + (staging->path() / "curve.csv").string());
        staging->commit(args.force);
    } catch (const std::exception& e) {
        std::cerr << "gmdem: --out " << args.out_dir << ": writing the results failed: " << e.what() << "\n";
        return kExitJobFailed;
    }
    std::cout << outcome.summary.dump(2) << "\n";
    return kExitOk;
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
    cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace gmdem::cli
