#include "server/jobs/child_jobs.hpp"

#include <algorithm>
#include <thread>

#include "engine/io/job_runner.hpp"
#include "server/jobs/parameter_resolver.hpp"
#include "server/util/ids.hpp"

namespace gmdem::server {

using nlohmann::json;

ChildJobs::ChildJobs(Store& store, const JobValidator& validator, int parallelism,
                     std::chrono::milliseconds poll_interval)
    : store_(store),
      validator_(validator),
      parallelism_(std::max(1, parallelism)),
      poll_interval_(poll_interval) {}

analysis::ChildPreparer ChildJobs::preparer() const {
    io::JobLimits limits;
    limits.max_particles = validator_.max_particles();
    return analysis::make_child_preparer(&validator_.registry(), store_parameter_set_lookup(store_), limits);
}

void ChildJobs::cancel_children(const std::string& parent_id) {
    const auto running = store_.cancel_descendants(parent_id);
    if (executor_)
        for (const auto& id : running) executor_->cancel(id);
}

ChildJobRun::ChildJobRun(ChildJobs& jobs, const JobRecord& parent, const std::atomic<bool>* cancel,
                         ChildProgressFn progress)
    : jobs_(jobs), parent_(parent), cancel_(cancel), progress_(std::move(progress)) {}

analysis::ChildRunner ChildJobRun::runner() {
    return [this](const json& job, const std::string& label) {
        const JobRecord child = run_child(job, label);
        return child.summary.is_null() ? json::object() : child.summary;
    };
}

analysis::CurveRunner ChildJobRun::curve_runner() {
    return [this](const json& job, const std::string& label) {
        const JobRecord child = run_child(job, label);
        io::RunOutcome out;
        out.summary = child.summary.is_null() ? json::object() : child.summary;
        auto curve = jobs_.store().curve(child.id);
        if (!curve) throw io::JobError("child job " + child.id + " succeeded without a curve");
        out.curve = std::move(*curve);
        return out;
    };
}

std::string ChildJobRun::child_id(const std::string& label) const {
    std::lock_guard lock(mutex_);
    auto it = ids_.find(label);
    return it == ids_.end() ? std::string() : it->second;
}

int ChildJobRun::reused() const {
    std::lock_guard lock(mutex_);
    return reused_;
}

bool ChildJobRun::parent_cancelled() {
    return (cancel_ && cancel_->load()) || store_cancelled_.load();
}

JobRecord ChildJobRun::run_child(const json& job, const std::string& label) {
    if (parent_cancelled()) throw io::JobCancelled();
    Store& store = jobs_.store();
    const std::string stem = "c" + fnv1a64_hex(job.dump());
    NewJob nj;
    {
        std::lock_guard lock(mutex_);
        nj.child_key = stem + "." + std::to_string(occurrences_[stem]++);
    }
    nj.kind = job.value("kind", "");
    nj.label = label;
    nj.priority = parent_.priority;
    nj.max_attempts = parent_.max_attempts;
    nj.job = job;
    nj.parent_id = parent_.id;
    nj.request_hash = fnv1a64_hex(job.dump());
    if (job.contains("parameters") && job["parameters"].is_object()) {
        const json& p = job["parameters"];
        if (p.contains("inline")) nj.resolved_parameters = p["inline"];
        if (p.contains("resolved_from") && p["resolved_from"].is_object()) {
            nj.parameter_set = p["resolved_from"].value("set", "");
            nj.parameter_set_revision = p["resolved_from"].value("revision", 0);
        }
    }
    const InsertResult inserted = store.insert_job(nj);
    const std::string id = inserted.job.id;
    {
        std::lock_guard lock(mutex_);
        ids_[label] = id;
        if (inserted.outcome == InsertOutcome::Replayed && is_terminal_status(inserted.job.status)) ++reused_;
    }
    if (inserted.outcome == InsertOutcome::Created && jobs_.executor()) jobs_.executor()->wake();

    JobRecord child = inserted.job;
    auto last_cancel_poll = std::chrono::steady_clock::now();
    while (!is_terminal_status(child.status)) {
        if (!lent_.exchange(true) && jobs_.executor()) jobs_.executor()->lend_slot(parent_.id);
        if (parent_cancelled()) throw io::JobCancelled();  // the store cascade cancels the children
        if (progress_) progress_(label, child.progress_fraction);
        std::this_thread::sleep_for(jobs_.poll_interval());
        const auto now = std::chrono::steady_clock::now();
        if (now - last_cancel_poll > std::chrono::seconds(1)) {  // a cancel written by another process
            last_cancel_poll = now;
            if (store.cancel_requested(parent_.id)) store_cancelled_ = true;
        }
        auto fresh = store.get_job(id);
        if (!fresh) throw io::JobError("child job " + id + " vanished from the store");
        child = std::move(*fresh);
    }
    if (child.status == kSucceeded) {
        if (progress_) progress_(label, 1.0);
        return child;
    }
    if (child.status == kCancelled) {
        if (parent_cancelled()) throw io::JobCancelled();
        throw io::JobError("child job " + id + " was cancelled");
    }
    const std::string detail = child.problem.is_object()
                                   ? child.problem.value("detail", std::string("no reason recorded"))
                                   : std::string("no reason recorded");
    throw io::JobError("child job " + id + " failed: " + detail);
}

}  // namespace gmdem::server
