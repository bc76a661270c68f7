// The "sweep" job kind: a base job over a list or grid of overrides (engine/analysis/sweep.hpp). The
// summary is the sweep result (table, children, counts); the curve is the table, so /curve serves it.
//
// make_sweep_kind takes how children are prepared (validated, parameters resolved) and how they run; it is
// the in-process form (children in this worker, one after another), which tests and a daemon without the
// ChildJobs service use. register_sweep_kind registers that form plus run_with_children, what gmdemd runs:
// every child an ordinary job with this job as its parent (server/jobs/child_jobs.hpp), prepared against the
// store's parameter sets, up to the worker count at once; the parent's progress aggregates its children's,
// each row of the table and each entry of "children" carries its child's job_id.
#include <memory>

#include "engine/analysis/sweep.hpp"
#include "engine/io/parameter_resolution.hpp"
#include "server/jobs/child_jobs.hpp"
#include "server/jobs/child_progress.hpp"
#include "server/jobs/job_kind.hpp"

namespace gmdem::server {

namespace {

// The sweep result of children that ran as jobs: children[i].job_id and a job_id column in the table.
void add_child_job_ids(nlohmann::json& summary, const ChildJobRun& run) {
    auto& children = summary["children"];
    auto& table = summary["table"];
    table["columns"].push_back("job_id");
    for (std::size_t i = 0; i < children.size(); ++i) {
        const std::string id = run.child_id(children[i].value("label", ""));
        const nlohmann::json value =
            id.empty() ? nlohmann::json() : nlohmann::json(id);  // never submitted: invalid
        children[i]["job_id"] = value;
        if (i < table["rows"].size()) table["rows"][i].push_back(value);
    }
    summary["children_reused"] = run.reused();
}

RunOutcome run_sweep_as_parent(const nlohmann::json& job, const RunContext& ctx, const ParentRun& parent) {
    std::size_t total = 0;
    try {
        total = analysis::expand_sweep(job).size();
    } catch (const std::invalid_argument& e) {
        throw io::JobError(e.what());
    }
    ChildProgress progress(total, ctx.on_progress);
    ChildJobRun children(parent.children, parent.job, ctx.cancel,
                         [&progress](const std::string& label, double f) { progress.running(label, f); });
    analysis::SweepHooks hooks;
    hooks.parallelism = static_cast<std::size_t>(parent.children.parallelism());
    hooks.on_child_done = [&progress](std::size_t, std::size_t, const analysis::SweepChild& child,
                                      const analysis::SweepChildOutcome& out) {
        progress.done(child.label, out.succeeded);
    };
    RunOutcome outcome;
    try {
        outcome.summary = analysis::run_sweep(job, parent.children.preparer(), children.runner(), hooks);
    } catch (const std::invalid_argument& e) {
        throw io::JobError(e.what());
    }
    add_child_job_ids(outcome.summary, children);
    outcome.summary["kind"] = "sweep";
    outcome.curve = outcome.summary["table"];
    return outcome;
}

}  // namespace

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
    static const auto schemas =
        std::make_shared<io::SchemaRegistry>(io::SchemaRegistry::load(io::default_schema_dir()));
    auto prepare = analysis::make_child_preparer(
        schemas.get(), io::directory_parameter_sets(schemas->dir() / "parameter-sets", schemas.get()));
    JobKind kind = make_sweep_kind(std::move(prepare), [](const RunContext& ctx) {
        analysis::InProcessRunnerOptions o;
        o.threads = ctx.threads;
        o.cancel = ctx.cancel;
        return analysis::in_process_child_runner(o);
    });
    kind.run_with_children = run_sweep_as_parent;
    registry.add(std::move(kind));
}

}  // namespace gmdem::server
