// gmdem calibrate CAL.json --out DIR: the paper's calibration procedure in this process; write
// DIR/result.json (converged or failed, with provenance) and, when it converged, DIR/parameter-set.json
// (a parameter-set document that schemas/parameter-sets/ or POST /v1/parameter-sets accepts).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "engine/analysis/calibration.hpp"
#include "engine/analysis/child_preparation.hpp"
#include "engine/analysis/child_runner.hpp"
#include "engine/cli/commands.hpp"
#include "engine/cli/job_input.hpp"
#include "engine/cli/run_options.hpp"
#include "engine/cli/staging_dir.hpp"
#include "engine/io/parameter_resolution.hpp"

namespace gmdem::cli {

namespace {

struct CalibrateArgs : RunOptions {
    std::string file;
};

void write_json(const std::filesystem::path& path, const nlohmann::json& doc) {
    std::ofstream out(path, std::ios::binary);
    out << doc.dump(2) << "\n";
    out.close();
    if (!out) throw std::runtime_error("cannot write " + path.string());
}

int run_calibrate_command(const CalibrateArgs& args) {
    InputOptions options;
    options.schema_dir = args.schema_dir;
    options.limits.max_particles = args.max_particles;
    options.resolve = false;  // the base and puncture jobs are resolved by the calibration
    const PreparedJob prepared = prepare_job(args.file, options);
    if (prepared.exit_code != kExitOk) {
        print_input_errors(args.file, prepared);
        return prepared.exit_code;
    }
    if (prepared.job.value("kind", "") != "calibration") {
        std::cerr << args.file << ": /kind: gmdem calibrate takes a job of kind \"calibration\"\n";
        return kExitBadInput;
    }
    const std::filesystem::path schema_dir =
        args.schema_dir.empty() ? io::default_schema_dir() : std::filesystem::path(args.schema_dir);
    const io::SchemaRegistry registry = io::SchemaRegistry::load(schema_dir);
    io::JobLimits limits;
    limits.max_particles = args.max_particles;
    const auto prepare = analysis::make_child_preparer(
        &registry, io::directory_parameter_sets(schema_dir / "parameter-sets", &registry), limits);
    for (const char* member : {"base", "puncture"}) {  // bad input is exit 2, before any run
        if (!prepared.job.contains(member)) continue;
        try {
            (void)prepare(prepared.job[member]);
        } catch (const io::JobError& e) {
            std::cerr << args.file << ": /" << member << ": " << e.what() << "\n";
            return kExitBadInput;
        }
    }
    int out_error = kExitOk;
    std::unique_ptr<StagingDir> staging = open_out_dir(args, out_error);
    if (!staging) return out_error;

    const std::atomic<bool>* interrupted = arm_interrupt_flag();
    analysis::InProcessRunnerOptions ro;
    ro.threads = args.threads;
    ro.cancel = interrupted;
    if (!args.quiet)
        ro.on_child_start = [](const std::string& label) {
            std::fprintf(stderr, "gmdem: running %s\n", label.c_str());
            std::fflush(stderr);
        };
    analysis::CalibrationHooks hooks;
    if (!args.quiet)
        hooks.on_child_done = [](const std::string&, const nlohmann::json& s, int runs, int) {
            std::fprintf(stderr,
                         "gmdem:   run %d done: yield %.4g kN/m, secant %.4g MPa, initial %.4g MPa, %.1f s\n",
                         runs, s.value("yield_strength_kN_per_m", 0.0), s.value("secant_modulus_MPa", 0.0),
                         s.value("initial_modulus_MPa", 0.0), s.value("wall_seconds", 0.0));
            std::fflush(stderr);
        };

    nlohmann::json result;
    int code = kExitOk;
    std::string failure;
    try {
        result =
            analysis::run_calibration(prepared.job, prepare, analysis::in_process_child_runner(ro), hooks);
    } catch (const analysis::CalibrationFailed& e) {
        result = e.result;
        failure = e.what();
        code = kExitJobFailed;
    } catch (const io::JobCancelled&) {
        std::cerr << args.file << ": cancelled; nothing written to " << args.out_dir << "\n";
        return kExitCancelled;
    } catch (const std::exception& e) {
        std::cerr << args.file << ": the calibration failed (internal error): " << e.what() << "\n";
        return kExitJobFailed;
    }
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    result["calibration"] = prepared.job;
    try {
        write_json(staging->path() / "result.json", result);
        if (code == kExitOk) write_json(staging->path() / "parameter-set.json", result["parameter_set"]);
        staging->commit(args.force);
    } catch (const std::exception& e) {
        std::cerr << "gmdem: --out " << args.out_dir << ": writing the results failed: " << e.what() << "\n";
        return kExitJobFailed;
    }
    nlohmann::json brief = {{"status", result["status"]},
                            {"final", result.value("final", nlohmann::json())},
                            {"puncture", result.value("puncture", nlohmann::json())},
                            {"iterations", result["provenance"]["iterations"]},
                            {"wall_seconds", result["provenance"]["wall_seconds"]}};
    if (code == kExitOk)
        brief["parameters"] = result["parameters"];
    else
        brief["best"] = result.value("best", nlohmann::json());
    std::cout << brief.dump(2) << "\n";
    if (code != kExitOk) std::cerr << args.file << ": the calibration did not converge: " << failure << "\n";
    return code;
}

}  // namespace

void add_calibrate_command(CLI::App& app, int& exit_code) {
    auto args = std::make_shared<CalibrateArgs>();
    auto* cmd = app.add_subcommand(
        "calibrate",
        "Run a calibration job (the paper's section 3: alpha fixed, E_i to the modulus, Cn = Cs to the yield "
        "strength, then a puncture prediction); write DIR/result.json and DIR/parameter-set.json. Exit 1 "
        "when "
        "it does not converge (result.json then holds the best point and why)");
    cmd->add_option("calibration", args->file, "calibration job file (JSON, kind \"calibration\")")
        ->required();
    add_run_options(cmd, *args, "engine threads per child", "child specimens");
    cmd->callback([args, &exit_code] { exit_code = run_calibrate_command(*args); });
}

}  // namespace gmdem::cli
