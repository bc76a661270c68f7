// The "sweep" job kind: a base job over a list or grid of overrides (engine/analysis/sweep.hpp). The
// summary is the sweep result (table, children, counts); the curve is the table, so /curve serves it.
//
// make_sweep_kind takes how children are prepared (validated, parameters resolved: the server passes a
// store-backed lookup) and how they run (the server passes a runner that submits each child as an ordinary
// job with this job as its parent and waits; children may then run in parallel on other workers).
// register_sweep_kind registers the in-process default: children resolved against the schema folder's
// parameter sets and run one after another in this worker. Wiring: declare both in job_kind.hpp and call
// register_sweep_kind from register_builtin_kinds (the server's owner decides when).
#include <memory>

#include "engine/analysis/sweep.hpp"
#include "engine/io/parameter_resolution.hpp"
#include "server/jobs/job_kind.hpp"

namespace gmdem::server {

using ChildRunnerFactory = std::function<analysis::ChildRunner(const RunContext&)>;
JobKind make_sweep_kind(analysis::ChildPreparer prepare, ChildRunnerFactory runner_for);
void register_sweep_kind(KindRegistry& registry);

JobKind make_sweep_kind(analysis::ChildPreparer prepare, ChildRunnerFactory runner_for) {
    auto run = [prepare = std::move(prepare), runner_for = std::move(runner_for)](const nlohmann::json& job,
                                                                                 const RunContext& ctx) {
        analysis::SweepHooks hooks;
        if (ctx.on_progress)
            hooks.on_child_done = [&ctx](std::size_t done, std::size_t all, const analysis::SweepChild& child,
                                         const analysis::SweepChildOutcome& out) {
                io::Progress p;
                p.fraction = all ? static_cast<double>(done) / static_cast<double>(all) : 1.0;
                p.step = done;
                p.message = "child " + std::to_string(done) + "/" + std::to_string(all) +
                            (out.succeeded ? " succeeded: " : " failed: ") + child.label;
                ctx.on_progress(p);
            };
        RunOutcome outcome;
        try {
            outcome.summary = analysis::run_sweep(job, prepare, runner_for(ctx), hooks);
        } catch (const std::invalid_argument& e) {
            throw io::JobError(e.what());
        }
        outcome.summary["kind"] = "sweep";
        outcome.curve = outcome.summary["table"];
        return outcome;
    };
    return {"sweep", "job-sweep", "a base job over a list or grid of overrides; one table of results", run};
}

void register_sweep_kind(KindRegistry& registry) {
    static const auto schemas = std::make_shared<io::SchemaRegistry>(io::SchemaRegistry::load(io::default_schema_dir()));
    auto prepare = analysis::make_child_preparer(
        schemas.get(), io::directory_parameter_sets(schemas->dir() / "parameter-sets", schemas.get()));
    registry.add(make_sweep_kind(std::move(prepare), [](const RunContext& ctx) {
        analysis::InProcessRunnerOptions o;
        o.threads = ctx.threads;
        o.cancel = ctx.cancel;
        return analysis::in_process_child_runner(o);
    }));
}

}  // namespace gmdem::server
