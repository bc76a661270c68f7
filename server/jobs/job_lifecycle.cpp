#include "server/jobs/job_lifecycle.hpp"

#include <iostream>
#include <new>
#include <thread>

#include "engine/version.hpp"
#include "server/jobs/child_jobs.hpp"
#include "server/util/clock.hpp"

namespace gmdem::server {

using nlohmann::json;

// The job's progress into the store, at most every progress_interval; the last update the throttle held
// back is written by flush(), so a job's last word is not lost. Every second it also reads the store's
// cancel flag (a cancel written by another process, or missed in memory).
class JobLifecycle::ProgressRecorder {
  public:
    ProgressRecorder(Store& store, const JobRecord& job, std::chrono::milliseconds interval,
                     std::atomic<bool>& cancel)
        : store_(store),
          job_(job),
          interval_(interval),
          cancel_(cancel),
          last_write_(std::chrono::steady_clock::now() - interval),
          last_cancel_poll_(std::chrono::steady_clock::now()) {}

    void operator()(const io::Progress& p) {
        const auto now = std::chrono::steady_clock::now();
        if (now - last_write_ < interval_) {
            dropped_ = p;
            return;
        }
        dropped_.reset();
        last_write_ = now;
        write(p);
        if (now - last_cancel_poll_ > std::chrono::seconds(1)) {
            last_cancel_poll_ = now;
            try {
                if (store_.cancel_requested(job_.id)) cancel_ = true;
            } catch (const std::exception&) {
            }
        }
    }
    void flush() {
        if (dropped_) write(*dropped_);
        dropped_.reset();
    }

  private:
    void write(const io::Progress& p) {
        try {
            store_.update_progress(job_.id, p.fraction, static_cast<std::int64_t>(p.step), p.message);
        } catch (const std::exception& e) {
            std::cerr << "gmdemd: job " << job_.id << ": progress not recorded: " << e.what() << "\n";
        }
    }
    Store& store_;
    const JobRecord& job_;
    std::chrono::milliseconds interval_;
    std::atomic<bool>& cancel_;
    std::chrono::steady_clock::time_point last_write_, last_cancel_poll_;
    std::optional<io::Progress> dropped_;
};

JobLifecycle::JobLifecycle(Store& store, const KindRegistry& kinds, Metrics* metrics,
                           LifecycleOptions options)
    : store_(store), kinds_(kinds), metrics_(metrics), options_(std::move(options)) {
    if (options_.runs_root.empty()) options_.runs_root = options_.artifacts_root.parent_path() / "runs";
}

std::optional<JobRecord> JobLifecycle::claim() {
    return store_.claim_next(gmdem::engine_version());
}

WorkerPaths JobLifecycle::worker_paths(const std::string& job_id) const {
    return {options_.runs_root / job_id, options_.artifacts_root / job_id};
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

void JobLifecycle::observe_duration(const JobRecord& job) {
    std::chrono::system_clock::time_point started;
    if (metrics_ && !job.started_at.empty() && parse_rfc3339(job.started_at, started))
        metrics_->observe_job_duration(
            job.kind, std::chrono::duration<double>(std::chrono::system_clock::now() - started).count());
}

void JobLifecycle::finish_durably(const JobRecord& job, const JobFinish& finish,
                                  const std::atomic<bool>* stopping) {
    for (int failures = 0;; ++failures) {
        try {
            store_.finish_job(job.id, finish);
            return;
        } catch (const std::exception& e) {
            // One line for the first failure and then one a minute, not one a second.
            if (failures % 60 == 0)
                std::cerr << "gmdemd: recording the end of job " << job.id
                          << " failed (retrying each second): " << e.what() << "\n";
            if (stopping && stopping->load()) throw;
            std::this_thread::sleep_for(std::chrono::seconds(1));
        }
    }
}

void JobLifecycle::finish_failed(const JobRecord& job, json problem) {
    if (!problem.contains("status")) problem["status"] = 500;
    JobFinish f;
    f.status = kFailed;
    std::cerr << "gmdemd: job " << job.id << " failed: " << problem.value("detail", std::string()) << "\n";
    f.problem = std::move(problem);
    finish_durably(job, f, nullptr);
    if (children_) children_->cancel_children(job.id);  // nothing of a failed parent keeps running
    observe_duration(job);
}

void JobLifecycle::finish_failed(const JobRecord& job, const std::string& type, const std::string& title,
                                 const std::string& detail) {
    finish_failed(job, {{"type", "urn:gmdem:problem:" + type}, {"title", title}, {"detail", detail}});
}

void JobLifecycle::run_claimed_job(const JobRecord& job, std::atomic<bool>& cancel,
                                   const std::atomic<bool>& stopping) {
    // A cancel that came between the claim and the executor's registration of this job reached only the
    // store: read it once here (the executor has registered the flag by now).
    try {
        if (store_.cancel_requested(job.id)) cancel = true;
    } catch (const std::exception&) {
    }
    const JobKind* kind = kinds_.find(job.kind);
    if (!kind || !kind->run) {
        finish_failed(job, "unknown-kind", "Unknown job kind",
                      "this gmdemd has no job kind '" + job.kind + "'");
        return;
    }
    if (kind->runs_in_worker && options_.launcher)
        run_in_worker(job, cancel, stopping, false);
    else
        run_in_process(job, *kind, cancel, stopping);
}

void JobLifecycle::reattach_job(const JobRecord& job, std::atomic<bool>& cancel,
                                const std::atomic<bool>& stopping) {
    if (job.cancel_requested) cancel = true;
    run_in_worker(job, cancel, stopping, true);
}

bool JobLifecycle::finish_from_committed_result(const JobRecord& job) {
    const JobKind* kind = kinds_.find(job.kind);
    if (!kind || !kind->runs_in_worker) return false;
    const WorkerPaths paths = worker_paths(job.id);
    WorkerLeftovers left = collect_worker_run(paths);
    if (!left.committed) return false;
    JobFinish f;
    f.status = kSucceeded;
    f.summary = std::move(left.summary);
    f.curve = std::move(left.curve);
    f.artifact_dir = paths.artifact_dir.string();
    store_.finish_job(job.id, f);
    return true;
}

void JobLifecycle::run_in_worker(const JobRecord& job, std::atomic<bool>& cancel,
                                 const std::atomic<bool>& stopping, bool reattach) {
    WorkerLauncher& launcher = *options_.launcher;
    const WorkerTask task{job.id, job.label, job.attempts, worker_paths(job.id)};
    ProgressRecorder progress(store_, job, options_.progress_interval, cancel);
    WorkerWatch watch;
    watch.cancel = &cancel;
    watch.stopping = &stopping;
    watch.on_progress = [&progress](const io::Progress& p) { progress(p); };
    watch.on_submitted = [&](const std::string& handle) {
        try {
            store_.set_runner(job.id, launcher.name(), handle);
        } catch (const std::exception& e) {
            std::cerr << "gmdemd: job " << job.id << ": its runner was not recorded: " << e.what() << "\n";
        }
    };
    WorkerReport report;
    if (reattach) {
        report = launcher.reattach(task, job.runner_handle, watch);
    } else {
        if (WorkerLeftovers left = collect_worker_run(task.paths); left.committed) {
            report.end = WorkerEnd::Finished;  // an earlier attempt committed before the daemon went down
        } else {
            try {
                prepare_worker_run(task.paths, engine_job(job));
            } catch (const std::exception& e) {
                // The disk is full or the folder unwritable: not the job's fault, so it runs again later.
                std::cerr << "gmdemd: job " << job.id << ": " << e.what() << "; requeued\n";
                std::this_thread::sleep_for(std::chrono::seconds(1));
                store_.requeue_lost(job.id, std::string("its run folder could not be prepared: ") + e.what());
                return;
            }
            report = launcher.run(task, watch);
        }
    }
    progress.flush();
    switch (report.end) {
        case WorkerEnd::Detached:
            return;  // re-attached after the restart
        case WorkerEnd::Lost:
            store_.requeue_lost(job.id, report.problem.is_object()
                                            ? report.problem.value("detail", std::string("its run was lost"))
                                            : std::string("its run was lost"));
            return;
        case WorkerEnd::Cancelled:
            if (stopping && !store_.cancel_requested(job.id)) {  // daemon stopping: back to the queue
                store_.requeue_interrupted(job.id);
                return;
            }
            {
                JobFinish f;
                f.status = kCancelled;
                finish_durably(job, f, &stopping);
            }
            if (children_) children_->cancel_children(job.id);
            observe_duration(job);
            return;
        case WorkerEnd::Failed:
            finish_failed(job, report.problem);
            return;
        case WorkerEnd::Finished:
            break;
    }
    WorkerLeftovers left = collect_worker_run(task.paths);
    if (!left.committed) {
        if (left.problem) {
            finish_failed(job, *left.problem);
        } else {
            const int code = report.resources.value("exit_code", -1);
            std::string detail = "the worker ended (exit code " + std::to_string(code) + ") without a result";
            if (const std::string line = last_log_line(task.paths); !line.empty())
                detail += "; its last words: " + line;
            finish_failed(job, "worker-no-result", "The job failed", detail);
        }
        return;
    }
    JobFinish f;
    f.status = kSucceeded;
    f.summary = std::move(left.summary);
    f.curve = std::move(left.curve);
    f.artifact_dir = task.paths.artifact_dir.string();
    finish_durably(job, f, &stopping);
    observe_duration(job);
}

void JobLifecycle::run_in_process(const JobRecord& job, const JobKind& kind, std::atomic<bool>& cancel,
                                  const std::atomic<bool>& stopping) {
    const std::filesystem::path artifact_dir = options_.artifacts_root / job.id;
    ProgressRecorder progress(store_, job, options_.progress_interval, cancel);
    RunContext ctx;
    ctx.cancel = &cancel;
    ctx.artifact_dir = artifact_dir;
    ctx.threads = options_.threads_per_job;
    ctx.on_progress = [&progress](const io::Progress& p) { progress(p); };

    JobFinish f;
    try {
        RunOutcome out = kind.run_with_children && children_
                             ? kind.run_with_children(engine_job(job), ctx, ParentRun{job, *children_})
                             : kind.run(engine_job(job), ctx);
        progress.flush();  // a sweep's "4/4 children done" is not lost to the throttle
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
    finish_durably(job, f, &stopping);
    if (children_ && f.status == kCancelled) children_->cancel_children(job.id);
    observe_duration(job);
}

}  // namespace gmdem::server
