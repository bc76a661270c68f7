// gmdem discrepancy JOB.json --out DIR: the discrepancy analysis in this process
// (engine/analysis/discrepancy.hpp). A named dataset is read from the schema folder's datasets/ (NAME.json,
// revision 1). Writes DIR/result.json (the report), DIR/overlays.json (measured, baseline and extended curves
// per test, for plots), DIR/errors.csv (per-test errors) and DIR/parameter-set.json (the selected model);
// prints the findings.
#include <cstdio>
#include <memory>
#include <sstream>

#include "engine/analysis/discrepancy.hpp"
#include "engine/analysis/table_csv.hpp"
#include "engine/analysis/test_simulation.hpp"
#include "engine/cli/commands.hpp"
#include "engine/cli/job_command.hpp"
#include "engine/io/dataset_resolution.hpp"

namespace gmdem::cli {

namespace {

struct DiscrepancyArgs : RunOptions {
    std::string file;
};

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

JobCommand discrepancy_command() {
    JobCommand c;
    c.name = c.kind = "discrepancy";
    c.what = "the discrepancy analysis";
    c.resolve_parameters = false;  // the children are resolved by the analysis
    c.check = [](JobCommandContext& ctx) -> std::vector<std::string> {
        nlohmann::json& job = ctx.job;
        const io::DatasetResolution ds = io::resolve_dataset(
            job["dataset"], io::directory_datasets(ctx.schema_dir / "datasets", &ctx.registry),
            &ctx.registry);
        std::vector<std::string> lines;
        for (const auto& e : ds.errors) lines.push_back(e.pointer + ": " + e.message);
        if (!lines.empty()) return lines;
        job["dataset"] = ds.dataset;
        // Parameter sets named by start / parameters are bad input too, found before any run.
        for (const char* member : {"start", "parameters"}) {
            if (!job.contains(member) || job[member] == "calibrate") continue;
            nlohmann::json probe = job.contains("tensile")
                                       ? job["tensile"]
                                       : analysis::default_discrepancy_templates()["tensile"];
            probe["kind"] = "tensile";
            probe["parameters"] = job[member];
            try {
                (void)ctx.prepare(probe);
            } catch (const io::JobError& e) {
                return {std::string("/") + member + ": " + e.what()};
            }
        }
        return {};
    };
    c.run = [](JobCommandContext& ctx) {
        analysis::DiscrepancyHooks hooks;
        if (!ctx.options.quiet)
            hooks.on_run = [](const std::string& label, int runs, const std::string& phase) {
                std::fprintf(stderr, "gmdem: run %d (%s): %s\n", runs, phase.c_str(), label.c_str());
                std::fflush(stderr);
            };
        analysis::DiscrepancyOutcome outcome = analysis::run_discrepancy(
            ctx.job, ctx.prepare, analysis::in_process_curve_runner(ctx.runner), hooks);
        nlohmann::json& result = outcome.result;
        result["job"] = ctx.job;
        result["job"]["dataset"].erase(
            "inline");  // the dataset is in the report's provenance by name/revision
        std::ostringstream csv;
        analysis::write_table_csv(outcome.table, csv);
        JobCommandOutput out;
        out.files = {{"result.json", result.dump(2) + "\n"},
                     {"overlays.json", outcome.overlays.dump() + "\n"},
                     {"parameter-set.json", result["parameter_set"].dump(2) + "\n"},
                     {"errors.csv", csv.str()}};
        if (!ctx.options.quiet) out.print = [result] { print_findings(result); };
        return out;
    };
    return c;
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
    cmd->callback(
        [args, &exit_code] { exit_code = run_job_command(discrepancy_command(), args->file, *args); });
}

}  // namespace gmdem::cli
