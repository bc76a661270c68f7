#include "engine/cli/job_command.hpp"

#include <csignal>
#include <fstream>
#include <iostream>
#include <memory>

#include "engine/cli/job_input.hpp"
#include "engine/io/job_runner.hpp"
#include "engine/io/parameter_resolution.hpp"

namespace gmdem::cli {

namespace {

void write_text(const std::filesystem::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace

int run_job_command(const JobCommand& command, const std::string& file, const RunOptions& options) {
    InputOptions input;
    input.schema_dir = options.schema_dir;
    input.limits.max_particles = options.max_particles;
    input.resolve = command.resolve_parameters;
    const PreparedJob prepared = prepare_job(file, input);
    if (prepared.exit_code != kExitOk) {
        print_input_errors(file, prepared);
        return prepared.exit_code;
    }
    if (!command.kind.empty() && prepared.job.value("kind", "") != command.kind) {
        std::cerr << file << ": /kind: gmdem " << command.name << " takes a job of kind \"" << command.kind
                  << "\"\n";
        return kExitBadInput;
    }
    const std::filesystem::path schema_dir =
        options.schema_dir.empty() ? io::default_schema_dir() : std::filesystem::path(options.schema_dir);
    // prepare_job loaded these schemas already, so this load does not fail.
    const io::SchemaRegistry registry = io::SchemaRegistry::load(schema_dir);
    io::JobLimits limits;
    limits.max_particles = options.max_particles;
    JobCommandContext ctx{
        options,
        file,
        prepared.job,
        schema_dir,
        registry,
        analysis::make_child_preparer(
            &registry, io::directory_parameter_sets(schema_dir / "parameter-sets", &registry), limits),
        {},
        {}};
    if (command.check) {
        const auto lines = command.check(ctx);
        for (const auto& line : lines) std::cerr << file << ": " << line << "\n";
        if (!lines.empty()) return kExitBadInput;
    }
    int out_error = kExitOk;
    std::unique_ptr<StagingDir> staging = open_out_dir(options, out_error);
    if (!staging) return out_error;

    ctx.runner.threads = options.threads;
    ctx.runner.cancel = arm_interrupt_flag();
    ctx.out_dir = staging->path();
    JobCommandOutput output;
    try {
        output = command.run(ctx);
    } catch (const io::JobCancelled&) {
        std::cerr << file << ": cancelled; nothing written to " << options.out_dir << "\n";
        return kExitCancelled;
    } catch (const io::JobError& e) {
        std::cerr << file << ": " << command.what << " failed: " << e.what() << "\n";
        return kExitJobFailed;
    } catch (const std::exception& e) {
        std::cerr << file << ": " << command.what << " failed (internal error): " << e.what() << "\n";
        return kExitJobFailed;
    }
    // The run is over: a signal now ends the process as usual instead of waiting for a safe point.
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);

    try {
        for (const auto& [name, contents] : output.files) write_text(staging->path() / name, contents);
        staging->commit(options.force);
    } catch (const std::exception& e) {
        std::cerr << "gmdem: --out " << options.out_dir << ": writing the results failed: " << e.what()
                  << "\n";
        return kExitJobFailed;
    }
    if (output.print) output.print();
    if (output.exit_code != kExitOk && !output.failure.empty())
        std::cerr << file << ": " << output.failure << "\n";
    return output.exit_code;
}

}  // namespace gmdem::cli
