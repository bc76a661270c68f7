#pragma once
// The job store: one SQLite file (WAL) holding jobs, revisioned documents (parameter sets, datasets) and
// events. Thread-safe: one connection guarded by a mutex; every write is one BEGIN IMMEDIATE transaction,
// so several processes (or a crashed one) never leave half a change. Implemented in jobs_store.cpp,
// documents_store.cpp, events_store.cpp; the typed shorthands of each kind beside its declaration
// (server/revisioned/parameter_sets.cpp, datasets.cpp).
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "server/revisioned/revisioned_resource.hpp"
#include "server/store/event_notifier.hpp"
#include "server/store/records.hpp"

namespace gmdem::server {

namespace sql {
class Connection;
}

struct JobFilter {
    std::string status, kind, label;  // "" = any
    std::string parent_id;            // "" = any; else only that job's children
    std::int64_t before_seq = 0;      // cursor: only jobs with created_seq < this (0 = from the newest)
    int limit = 50;
};

enum class InsertOutcome { Created, Replayed, KeyConflict };
struct InsertResult {
    InsertOutcome outcome;
    JobRecord job;  // the new job, or the original one for Replayed
};

enum class CancelOutcome { NotFound, AlreadyFinished, CancelledQueued, RequestedRunning };

struct JobFinish {
    std::string status;  // succeeded | failed | cancelled
    nlohmann::json summary, curve, problem;
    std::string artifact_dir;
};

struct DocumentPut {
    DocumentRecord record;  // the new revision, or the latest one when the body equals it
    bool created = false;
};

struct DatasetPut {
    DatasetRecord dataset;  // the new revision, or the latest one when the document equals it
    bool created = false;
};

struct StatusCount {
    std::string status, kind;
    std::int64_t count;
};

class Store {
  public:
    explicit Store(const std::filesystem::path& file);
    ~Store();

    // jobs
    InsertResult insert_job(const NewJob& job);
    std::optional<JobRecord> get_job(const std::string& id);
    std::vector<JobRecord> list_jobs(const JobFilter& filter);
    // Atomically moves the best queued job (priority, then queue order: FIFO, a job requeued after a crash
    // behind the jobs queued before it) to running, attempts + 1.
    std::optional<JobRecord> claim_next(const std::string& engine_version);
    void update_progress(const std::string& id, double fraction, std::int64_t step,
                         const std::string& message);
    void finish_job(const std::string& id, const JobFinish& finish);
    // Shutdown: back to queued without consuming the attempt.
    void requeue_interrupted(const std::string& id);
    // Cancelling a job cancels its descendants (children of a sweep, ...) too: queued ones at once, running
    // ones asked to stop; their ids are added to running_descendants when given (the executor stops them).
    CancelOutcome request_cancel(const std::string& id,
                                 std::vector<std::string>* running_descendants = nullptr);
    // The same cascade for a parent that ended (failed, cancelled) with children unfinished; returns the ids
    // of the running ones.
    std::vector<std::string> cancel_descendants(const std::string& id);
    bool cancel_requested(const std::string& id);
    std::optional<nlohmann::json> curve(const std::string& id);
    // Start-up after a crash: running jobs go back to the queue without using an attempt, behind the jobs
    // queued before the restart; a job interrupted kMaxInterruptions times fails instead, one whose cancel
    // was asked for is cancelled. `only`: just these ids (a recovery retried once the disk has room again
    // must not touch jobs started since). Returns how many.
    int recover_interrupted_jobs(const std::vector<std::string>* only = nullptr);
    std::vector<std::string> running_job_ids();
    static constexpr int kMaxInterruptions = 10;
    // Jobs now running, oldest first (start-up: recovery looks at each before requeueing).
    std::vector<JobRecord> running_jobs();
    // The launcher that runs the job's current attempt ("local", "slurm") and its handle there.
    void set_runner(const std::string& id, const std::string& runner, const std::string& handle);
    // A run that vanished (a scheduler lost it): back to the queue with its attempt counted, or failed with
    // `reason` when no attempt is left. Returns true when it was requeued.
    bool requeue_lost(const std::string& id, const std::string& reason);
    std::vector<StatusCount> count_jobs();
    std::int64_t queue_depth();

    // revisioned documents (immutable; put adds revision + 1, unless the resource's
    // same_body_adds_no_revision and the body equals the latest revision's)
    DocumentPut put_document(const RevisionedResource& resource, const std::string& name,
                             const nlohmann::json& body);
    // Seeds revision 1 if the name has no revision yet; returns true if it wrote.
    bool seed_document(const RevisionedResource& resource, const std::string& name,
                       const nlohmann::json& body);
    std::optional<DocumentRecord> get_document(const RevisionedResource& resource, const std::string& name,
                                               int revision = 0);  // 0 = latest
    // The latest revision of each name, by name, without the unlisted columns.
    std::vector<DocumentRecord> list_documents(const RevisionedResource& resource);

    // parameter sets, typed (server/revisioned/parameter_sets.cpp)
    ParameterSetRecord put_parameter_set(const std::string& name, const std::string& description,
                                         const nlohmann::json& parameters);
    bool seed_parameter_set(const std::string& name, const std::string& description,
                            const nlohmann::json& parameters);
    std::optional<ParameterSetRecord> get_parameter_set(const std::string& name, int revision = 0);
    std::vector<ParameterSetRecord> list_parameter_sets();

    // measured datasets, typed (server/revisioned/datasets.cpp)
    DatasetPut put_dataset(const std::string& name, const nlohmann::json& document);
    bool seed_dataset(const std::string& name, const nlohmann::json& document);
    std::optional<DatasetRecord> get_dataset(const std::string& name, int revision = 0);
    std::vector<DatasetRecord> list_datasets();  // without the document

    // events
    void append_event(const std::string& job_id, const std::string& type, const nlohmann::json& data);
    std::vector<EventRecord> events_after(const std::string& job_id, std::int64_t after_seq, int limit = 100);
    std::int64_t latest_event_seq(const std::string& job_id);  // 0 when the job has none
    // on_event runs when the job may have new events: at once for events appended through this Store, within
    // kEventFallbackPoll for those another process appended. See EventNotifier::subscribe for the rules.
    std::shared_ptr<void> watch_events(const std::string& job_id, std::function<void()> on_event);
    static constexpr std::chrono::milliseconds kEventFallbackPoll{2000};

  private:
    void append_event_locked(const std::string& job_id, const std::string& type, const nlohmann::json& data);
    std::vector<std::string> cancel_descendants_locked(const std::string& id);
    std::unique_ptr<sql::Connection> db_;
    std::mutex mutex_;
    EventNotifier notifier_;  // after db_: its poll thread stops before the connection closes
};

}  // namespace gmdem::server
