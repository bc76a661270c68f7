// gmdem discrepancy JOB.json --out DIR: the discrepancy analysis in this process
// (engine/analysis/discrepancy.hpp). A named dataset is read from the schema folder's datasets/ (NAME.json,
// revision 1). Writes DIR/result.json (the report), DIR/overlays.json (measured, baseline and extended curves
// per test, for plots), DIR/errors.csv (per-test errors) and DIR/parameter-set.json (the selected model);
// prints the findings.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "engine/analysis/child_preparation.hpp"
#include "engine/analysis/discrepancy.hpp"
#include "engine/analysis/table_csv.hpp"
#include "engine/analysis/test_simulation.hpp"
#include "engine/cli/commands.hpp"
#include "engine/cli/job_input.hpp"
#include "engine/cli/run_options.hpp"
#include "engine/io/dataset_resolution.hpp"
#include "engine/io/parameter_resolution.hpp"

namespace gmdem::cli {

namespace {

struct DiscrepancyArgs : RunOptions {
    std::string file;
};

void write_text(const std::filesystem::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw std::runtime_error("cannot write " + path.string());
}

void print_findings(const nlohmann::json& r) {
    std::printf("%s\n", r.value("summary", std::string()).c_str());
    std::printf("%-24s %-6s %10s %10s %8s  %s\n", "effect", "kept", "held-out", "after", "gain",
                "parameters");
    for (const auto& f : r["candidates"]) {
        std::string params;
        for (const auto& p : f["parameters"]) {
            char buf[96];
            std::snprintf(buf, sizeof buf, "%s=%.4g ", p["name"].get<std::string>().c_str(),
                          p["value"].get<double>());
            params += buf;
        }
        const auto num = [](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : -1.0; };
        std::printf("%-24s %-6s %10.4f %10.4f %8.3f  %s\n", f["effect"].get<std::string>().c_str(),
                    f["kept"].get<bool>() ? "yes" : "no", num(f["heldout_error_before"]),
                    num(f["heldout_error_after"]), num(f["gain"]), params.c_str());
    }
    for (const auto& u : r["unexplained"])
        std::printf("unexplained: %s\n", u["note"].get<std::string>().c_str());
    for (const auto& s : r["data_support"]) std::printf("data: %s\n", s.get<std::string>().c_str());
}

int run_discrepancy_command(const DiscrepancyArgs& args) {
    InputOptions options;
    options.schema_dir = args.schema_dir;
    options.limits.max_particles = args.max_particles;
    options.resolve = false;  // the children are resolved by the analysis
    const PreparedJob prepared = prepare_job(args.file, options);
    if (prepared.exit_code != kExitOk) {
        print_input_errors(args.file, prepared);
        return prepared.exit_code;
    }
    if (prepared.job.value("kind", "") != "discrepancy") {
        std::cerr << args.file << ": /kind: gmdem discrepancy takes a job of kind \"discrepancy\"\n";
        return kExitBadInput;
    }
    const std::filesystem::path schema_dir =
        args.schema_dir.empty() ? io::default_schema_dir() : std::filesystem::path(args.schema_dir);
    const io::SchemaRegistry registry = io::SchemaRegistry::load(schema_dir);
    nlohmann::json job = prepared.job;
    const io::DatasetResolution ds = io::resolve_dataset(
        job["dataset"], io::directory_datasets(schema_dir / "datasets", &registry), &registry);
    if (!ds.errors.empty()) {
        for (const auto& e : ds.errors)
            std::cerr << args.file << ": " << e.pointer << ": " << e.message << "\n";
        return kExitBadInput;
    }
    job["dataset"] = ds.dataset;
    io::JobLimits limits;
    limits.max_particles = args.max_particles;
    const auto prepare = analysis::make_child_preparer(
        &registry, io::directory_parameter_sets(schema_dir / "parameter-sets", &registry), limits);

    // Parameter sets named by start / parameters are bad input (exit 2), found before any run.
    for (const char* member : {"start", "parameters"}) {
        if (!job.contains(member) || job[member] == "calibrate") continue;
        nlohmann::json probe =
            job.contains("tensile") ? job["tensile"] : analysis::default_discrepancy_templates()["tensile"];
        probe["kind"] = "tensile";
        probe["parameters"] = job[member];
        try {
            (void)prepare(probe);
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
    analysis::DiscrepancyHooks hooks;
    if (!args.quiet)
        hooks.on_run = [](const std::string& label, int runs, const std::string& phase) {
            std::fprintf(stderr, "gmdem: run %d (%s): %s\n", runs, phase.c_str(), label.c_str());
            std::fflush(stderr);
        };
    analysis::DiscrepancyOutcome out;
    try {
        out = analysis::run_discrepancy(job, prepare, analysis::in_process_curve_runner(ro), hooks);
    } catch (const io::JobCancelled&) {
        std::cerr << args.file << ": cancelled; nothing written to " << args.out_dir << "\n";
        return kExitCancelled;
    } catch (const io::JobError& e) {
        std::cerr << args.file << ": the discrepancy analysis failed: " << e.what() << "\n";
        return kExitJobFailed;
    } catch (const std::exception& e) {
        std::cerr << args.file << ": the discrepancy analysis failed (internal error): " << e.what() << "\n";
        return kExitJobFailed;
    }
    out.result["job"] = job;
    out.result["job"]["dataset"].erase(
        "inline");  // the dataset is in the report's provenance by name/revision
    try {
        write_text(staging->path() / "result.json", out.result.dump(2) + "\n");
        write_text(staging->path() / "overlays.json", out.overlays.dump() + "\n");
        write_text(staging->path() / "parameter-set.json", out.result["parameter_set"].dump(2) + "\n");
        std::ofstream csv(staging->path() / "errors.csv", std::ios::binary);
        analysis::write_table_csv(out.table, csv);
        csv.close();
        if (!csv) throw std::runtime_error("cannot write errors.csv");
        staging->commit(args.force);
    } catch (const std::exception& e) {
        std::cerr << "gmdem: --out " << args.out_dir << ": writing the results failed: " << e.what() << "\n";
        return kExitJobFailed;
    }
    if (!args.quiet) print_findings(out.result);
    return kExitOk;
}

}  // namespace

void add_discrepancy_command(CLI::App& app, int& exit_code) {
    auto args = std::make_shared<DiscrepancyArgs>();
    auto* cmd = app.add_subcommand(
        "discrepancy",
        "Run a discrepancy job: calibrate the paper's model on measured data, find where it departs, name "
        "the "
        "cause, fit the extension and measure its held-out gain; write DIR/result.json, overlays.json, "
        "errors.csv and parameter-set.json");
    cmd->add_option("job", args->file, "discrepancy job file (JSON, kind \"discrepancy\")")->required();
    add_run_options(cmd, *args, "engine threads per DEM run", "specimens");
    cmd->callback([args, &exit_code] { exit_code = run_discrepancy_command(*args); });
}

}  // namespace gmdem::cli
