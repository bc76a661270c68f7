// gmdem calibrate CAL.json --out DIR: the paper's calibration procedure in this process; write
// DIR/result.json (converged or failed, with provenance) and, when it converged, DIR/parameter-set.json
// (a parameter-set document that schemas/parameter-sets/ or POST /v1/parameter-sets accepts).
#include <cstdio>
#include <iostream>
#include <memory>

#include "engine/analysis/calibration.hpp"
#include "engine/cli/commands.hpp"
#include "engine/cli/job_command.hpp"
#include "engine/cli/job_input.hpp"

namespace gmdem::cli {

namespace {

struct CalibrateArgs : RunOptions {
    std::string file;
};

JobCommand calibrate_command() {
    JobCommand c;
    c.name = "calibrate";
    c.kind = "calibration";
    c.what = "the calibration";
    c.resolve_parameters = false;  // the base and puncture jobs are resolved by the calibration
    c.check = [](JobCommandContext& ctx) -> std::vector<std::string> {
        for (const char* member : {"base", "puncture"}) {
            if (!ctx.job.contains(member)) continue;
            try {
                (void)ctx.prepare(ctx.job[member]);
            } catch (const io::JobError& e) {
                return {std::string("/") + member + ": " + e.what()};
            }
        }
        return {};
    };
    c.run = [](JobCommandContext& ctx) {
        const bool quiet = ctx.options.quiet;
        if (!quiet)
            ctx.runner.on_child_start = [](const std::string& label) {
                std::fprintf(stderr, "gmdem: running %s\n", label.c_str());
                std::fflush(stderr);
            };
        analysis::CalibrationHooks hooks;
        if (!quiet)
            hooks.on_child_done = [](const std::string&, const nlohmann::json& s, int runs, int) {
                std::fprintf(
                    stderr,
                    "gmdem:   run %d done: yield %.4g kN/m, secant %.4g MPa, initial %.4g MPa, %.1f s\n",
                    runs, s.value("yield_strength_kN_per_m", 0.0), s.value("secant_modulus_MPa", 0.0),
                    s.value("initial_modulus_MPa", 0.0), s.value("wall_seconds", 0.0));
                std::fflush(stderr);
            };
        JobCommandOutput out;
        nlohmann::json result;
        try {
            result = analysis::run_calibration(ctx.job, ctx.prepare,
                                               analysis::in_process_child_runner(ctx.runner), hooks);
        } catch (const analysis::CalibrationFailed& e) {
            // Not converging is a result too: result.json holds the best point and why.
            result = e.result;
            out.exit_code = kExitJobFailed;
            out.failure = std::string("the calibration did not converge: ") + e.what();
        }
        result["calibration"] = ctx.job;
        out.files = {{"result.json", result.dump(2) + "\n"}};
        if (out.exit_code == kExitOk)
            out.files.push_back({"parameter-set.json", result["parameter_set"].dump(2) + "\n"});
        nlohmann::json brief = {{"status", result["status"]},
                                {"final", result.value("final", nlohmann::json())},
                                {"puncture", result.value("puncture", nlohmann::json())},
                                {"iterations", result["provenance"]["iterations"]},
                                {"wall_seconds", result["provenance"]["wall_seconds"]}};
        if (out.exit_code == kExitOk)
            brief["parameters"] = result["parameters"];
        else
            brief["best"] = result.value("best", nlohmann::json());
        out.print = [brief] { std::cout << brief.dump(2) << "\n"; };
        return out;
    };
    return c;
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
    cmd->callback(
        [args, &exit_code] { exit_code = run_job_command(calibrate_command(), args->file, *args); });
}

}  // namespace gmdem::cli
