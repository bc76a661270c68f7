#include "server/jobs/job_lifecycle.hpp"

#include <iostream>
#include <new>

#include "engine/version.hpp"
#include "server/jobs/child_jobs.hpp"
#include "server/util/clock.hpp"

namespace gmdem::server {

using nlohmann::json;

JobLifecycle::JobLifecycle(Store& store, const KindRegistry& kinds, Metrics* metrics,
                           LifecycleOptions options)
    : store_(store), kinds_(kinds), metrics_(metrics), options_(std::move(options)) {}

std::optional<JobRecord> JobLifecycle::claim() {
    return store_.claim_next(gmdem::engine_version());
}

json JobLifecycle::engine_job(const JobRecord& job) {
    json j = job.job;
    if (!job.resolved_dataset.is_null()) j["dataset"] = job.resolved_dataset;  // {"inline", "resolved_from"?}
    if (!j.contains("parameters")) return j;  // sweep, calibration: children carry their own
    json resolved = {{"inline", job.resolved_parameters}};
    if (!job.parameter_set.empty()) {
        resolved["resolved_from"] = {{"set", job.parameter_set}, {"revision", job.parameter_set_revision}};
        const json& given = job.job.contains("parameters") ? job.job["parameters"] : json();
        if (given.is_object() && given.contains("overrides"))
            resolved["resolved_from"]["overrides"] = given["overrides"];
        // A child job is stored already resolved: keep the overrides its parent applied.
        if (given.is_object() && given.contains("resolved_from") && given["resolved_from"].is_object() &&
            given["resolved_from"].contains("overrides"))
            resolved["resolved_from"]["overrides"] = given["resolved_from"]["overrides"];
    }
    j["parameters"] = resolved;
    return j;
}

void JobLifecycle::finish_failed(const JobRecord& job, const std::string& type, const std::string& title,
                                 const std::string& detail) {
    JobFinish f;
    f.status = kFailed;
    f.problem = {
        {"type", "urn:gmdem:problem:" + type}, {"title", title}, {"status", 500}, {"detail", detail}};
    store_.finish_job(job.id, f);
    if (children_) children_->cancel_children(job.id);  // nothing of a failed parent keeps running
    std::cerr << "gmdemd: job " << job.id << " failed: " << detail << "\n";
    if (metrics_ && !job.started_at.empty()) {
        std::chrono::system_clock::time_point started;
        if (parse_rfc3339(job.started_at, started))
            metrics_->observe_job_duration(
                job.kind, std::chrono::duration<double>(std::chrono::system_clock::now() - started).count());
    }
}

void JobLifecycle::run_claimed_job(const JobRecord& job, std::atomic<bool>& cancel,
                                   const std::atomic<bool>& stopping) {
    const auto started = std::chrono::steady_clock::now();
    const JobKind* kind = kinds_.find(job.kind);
    if (!kind || !kind->run) {
        finish_failed(job, "unknown-kind", "Unknown job kind",
                      "this gmdemd has no job kind '" + job.kind + "'");
        return;
    }
    const std::filesystem::path artifact_dir = options_.artifacts_root / job.id;
    auto last_write = std::chrono::steady_clock::now() - options_.progress_interval;
    auto last_cancel_poll = std::chrono::steady_clock::now();
    RunContext ctx;
    ctx.cancel = &cancel;
    ctx.artifact_dir = artifact_dir;
    ctx.threads = options_.threads_per_job;
    std::optional<gmdem::io::Progress> dropped;  // the last update the throttle skipped
    ctx.on_progress = [&](const gmdem::io::Progress& p) {
        const auto now = std::chrono::steady_clock::now();
        if (now - last_write < options_.progress_interval) {
            dropped = p;
            return;
        }
        dropped.reset();
        last_write = now;
        try {
            store_.update_progress(job.id, p.fraction, static_cast<std::int64_t>(p.step), p.message);
            // A cancel written by another process (or missed in memory) is seen here within a second.
            if (now - last_cancel_poll > std::chrono::seconds(1)) {
                last_cancel_poll = now;
                if (store_.cancel_requested(job.id)) cancel = true;
            }
        } catch (const std::exception& e) {
            std::cerr << "gmdemd: job " << job.id << ": progress not recorded: " << e.what() << "\n";
        }
    };

    JobFinish f;
    try {
        RunOutcome out = kind->run_with_children && children_
                             ? kind->run_with_children(engine_job(job), ctx, ParentRun{job, *children_})
                             : kind->run(engine_job(job), ctx);
        // The job's last word on its progress (a sweep's "4/4 children done") is not lost to the throttle.
        if (dropped) {
            try {
                store_.update_progress(job.id, dropped->fraction, static_cast<std::int64_t>(dropped->step),
                                       dropped->message);
            } catch (const std::exception& e) {
                std::cerr << "gmdemd: job " << job.id << ": progress not recorded: " << e.what() << "\n";
            }
        }
        f.status = kSucceeded;
        f.summary = std::move(out.summary);
        f.curve = std::move(out.curve);
        // A kind that produces a parameter set (calibration) gets it stored as the next revision of its name.
        if (f.summary.contains("parameter_set") && f.summary["parameter_set"].is_object()) {
            const json& ps = f.summary["parameter_set"];
            if (ps.contains("name") && ps["name"].is_string() && ps.contains("parameters") &&
                ps["parameters"].is_object()) {
                const auto rec = store_.put_parameter_set(ps["name"].get<std::string>(),
                                                          ps.value("description", ""), ps["parameters"]);
                f.summary["stored_parameter_set"] = {{"name", rec.name}, {"revision", rec.revision}};
            }
        }
        if (std::filesystem::exists(artifact_dir)) f.artifact_dir = artifact_dir.string();
    } catch (const gmdem::io::JobCancelled&) {
        if (stopping && !store_.cancel_requested(job.id)) {  // daemon stopping: back to the queue
            store_.requeue_interrupted(job.id);
            return;
        }
        f.status = kCancelled;
    } catch (const gmdem::io::JobError& e) {
        finish_failed(job, "job-error", "The job failed", e.what());
        return;
    } catch (const std::bad_alloc&) {
        finish_failed(
            job, "out-of-memory", "Out of memory",
            "the job ran out of memory; reduce the specimen (scale, layers) or raise the sphere size");
        return;
    } catch (const std::exception& e) {
        finish_failed(job, "internal-error", "The job failed", std::string("unexpected error: ") + e.what());
        return;
    } catch (...) {
        finish_failed(job, "internal-error", "The job failed", "unexpected non-standard exception");
        return;
    }
    store_.finish_job(job.id, f);
    if (children_ && f.status == kCancelled) children_->cancel_children(job.id);
    if (metrics_)
        metrics_->observe_job_duration(
            job.kind, std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
}

}  // namespace gmdem::server
