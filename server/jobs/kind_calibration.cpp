// The "calibration" job kind: the paper's procedure (engine/analysis/calibration.hpp). The summary is the
// calibration result (complete parameter set under "parameter_set", provenance, puncture prediction); the
// curve is the run history (one row per child: E_i, Cn = Cs, modulus, yield strength). A calibration that
// does not converge throws analysis::CalibrationFailed (an io::JobError): its what() is the reason, and
// its .result the full document with the best point.
//
// make_calibration_kind / register_calibration_kind: as in kind_sweep.cpp. make_calibration_kind is the
// in-process form; register_calibration_kind adds run_with_children, what gmdemd runs: every tensile and
// puncture run an ordinary child job of this one (sequential by nature: each depends on the last), prepared
// against the store's parameter sets; after a restart the runs that ended are reused, not repeated. Storing
// the result as a new parameter-set revision named by "output_set" is the server's (JobLifecycle; the
// summary's parameter_set is a parameter-set document).
#include <memory>

#include "engine/analysis/calibration.hpp"
#include "engine/io/parameter_resolution.hpp"
#include "server/jobs/child_jobs.hpp"
#include "server/jobs/job_kind.hpp"

namespace gmdem::server {

using CalibrationRunnerFactory = std::function<analysis::ChildRunner(const RunContext&)>;
JobKind make_calibration_kind(analysis::ChildPreparer prepare, CalibrationRunnerFactory runner_for);
void register_calibration_kind(KindRegistry& registry);

namespace {

nlohmann::json run_history(const nlohmann::json& result) {
    nlohmann::json rows = nlohmann::json::array();
    int i = 0;
    for (const auto& c : result["provenance"]["children"]) {
        if (!c.contains("summary") || c["job"].value("kind", "") != "tensile") continue;
        const auto& p = c["job"]["parameters"]["inline"];
        const auto& s = c["summary"];
        rows.push_back({++i, p.value("particle_modulus_Pa", 0.0), p.value("normal_cohesion_Pa", 0.0),
                        s.value("secant_modulus_MPa", 0.0), s.value("initial_modulus_MPa", 0.0),
                        s.value("yield_strength_kN_per_m", 0.0), s.value("elongation_at_yield", 0.0)});
    }
    return {{"columns",
             {"run", "particle_modulus_Pa", "cohesion_Pa", "secant_modulus_MPa", "initial_modulus_MPa",
              "yield_strength_kN_per_m", "elongation_at_yield"}},
            {"rows", std::move(rows)}};
}

analysis::CalibrationHooks progress_hooks(const RunContext& ctx) {
    analysis::CalibrationHooks hooks;
    if (ctx.on_progress)
        hooks.on_child_done = [&ctx](const std::string& label, const nlohmann::json&, int runs, int most) {
            io::Progress p;
            p.fraction = most > 0 ? std::min(0.95, static_cast<double>(runs) / most) : 0.0;
            p.step = static_cast<std::uint64_t>(runs);
            p.message = "run " + std::to_string(runs) + ": " + label;
            ctx.on_progress(p);
        };
    return hooks;
}

RunOutcome calibration_outcome(nlohmann::json summary) {
    RunOutcome outcome;
    outcome.summary = std::move(summary);
    outcome.summary["kind"] = "calibration";
    outcome.curve = run_history(outcome.summary);
    return outcome;
}

// Each child of provenance.children gets the job_id of the child job that ran it.
RunOutcome run_calibration_as_parent(const nlohmann::json& job, const RunContext& ctx,
                                     const ParentRun& parent) {
    ChildJobRun children(parent.children, parent.job, ctx.cancel);
    auto summary =
        analysis::run_calibration(job, parent.children.preparer(), children.runner(), progress_hooks(ctx));
    if (summary.contains("provenance") && summary["provenance"].contains("children"))
        for (auto& c : summary["provenance"]["children"])
            if (c.is_object() && c.contains("label")) {
                const std::string id = children.child_id(c.value("label", ""));
                if (!id.empty()) c["job_id"] = id;
            }
    summary["children_reused"] = children.reused();
    return calibration_outcome(std::move(summary));
}

}  // namespace

JobKind make_calibration_kind(analysis::ChildPreparer prepare, CalibrationRunnerFactory runner_for) {
    auto run = [prepare = std::move(prepare), runner_for = std::move(runner_for)](const nlohmann::json& job,
                                                                                  const RunContext& ctx) {
        return calibration_outcome(
            analysis::run_calibration(job, prepare, runner_for(ctx), progress_hooks(ctx)));
    };
    return {"calibration", "job-calibration",
            "the paper's calibration: alpha fixed, E_i to the modulus, Cn = Cs to the yield strength, "
            "puncture predicted",
            run};
}

void register_calibration_kind(KindRegistry& registry) {
    static const auto schemas =
        std::make_shared<io::SchemaRegistry>(io::SchemaRegistry::load(io::default_schema_dir()));
    auto prepare = analysis::make_child_preparer(
        schemas.get(), io::directory_parameter_sets(schemas->dir() / "parameter-sets", schemas.get()));
    JobKind kind = make_calibration_kind(std::move(prepare), [](const RunContext& ctx) {
        analysis::InProcessRunnerOptions o;
        o.threads = ctx.threads;
        o.cancel = ctx.cancel;
        return analysis::in_process_child_runner(o);
    });
    kind.run_with_children = run_calibration_as_parent;
    registry.add(std::move(kind));
}

}  // namespace gmdem::server
