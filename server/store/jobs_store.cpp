#include <algorithm>
#include <chrono>

#include "server/store/migrations.hpp"
#include "server/store/sqlite.hpp"
#include "server/store/store.hpp"
#include "server/util/clock.hpp"
#include "server/util/ids.hpp"

namespace gmdem::server {

using nlohmann::json;

bool is_terminal_status(const std::string& s) {
    return s == kSucceeded || s == kFailed || s == kCancelled;
}

namespace {

constexpr const char* kJobColumns =
    "created_seq, id, kind, label, priority, status, job_json, resolved_parameters_json, parameter_set, "
    "parameter_set_revision, attempts, max_attempts, progress_fraction, progress_step, progress_message, "
    "created_at, started_at, finished_at, engine_version, summary_json, curve_json IS NOT NULL, "
    "artifact_dir, "
    "problem_json, cancel_requested, parent_id, resolved_dataset_json, child_key, interruptions, "
    "progress_eta_s, runner, runner_handle";

json parse_or_null(const sql::Statement& st, int col) {
    if (st.is_null(col)) return nullptr;
    return json::parse(st.text(col), nullptr, false);
}

JobRecord read_job(const sql::Statement& st) {
    JobRecord r;
    r.created_seq = st.integer(0);
    r.id = st.text(1);
    r.kind = st.text(2);
    r.label = st.text(3);
    r.priority = static_cast<int>(st.integer(4));
    r.status = st.text(5);
    r.job = parse_or_null(st, 6);
    r.resolved_parameters = parse_or_null(st, 7);
    r.parameter_set = st.text(8);
    r.parameter_set_revision = static_cast<int>(st.integer(9));
    r.attempts = static_cast<int>(st.integer(10));
    r.max_attempts = static_cast<int>(st.integer(11));
    r.progress_fraction = st.real(12);
    r.progress_step = st.integer(13);
    r.progress_message = st.text(14);
    r.created_at = st.text(15);
    r.started_at = st.text(16);
    r.finished_at = st.text(17);
    r.engine_version = st.text(18);
    r.summary = parse_or_null(st, 19);
    r.has_curve = st.integer(20) != 0;
    r.artifact_dir = st.text(21);
    r.problem = parse_or_null(st, 22);
    r.cancel_requested = st.integer(23) != 0;
    r.parent_id = st.text(24);
    r.resolved_dataset = parse_or_null(st, 25);
    r.child_key = st.text(26);
    r.interruptions = static_cast<int>(st.integer(27));
    r.progress_eta_s = st.is_null(28) ? -1.0 : st.real(28);
    r.runner = st.text(29);
    r.runner_handle = st.text(30);
    return r;
}

std::optional<JobRecord> select_job(sql::Connection& db, const std::string& id) {
    sql::Statement st(db, std::string("SELECT ") + kJobColumns + " FROM jobs WHERE id = ?1");
    st.bind(1, id);
    if (!st.step()) return std::nullopt;
    return read_job(st);
}

json interrupted_problem(int interruptions) {
    return {{"type", "urn:gmdem:problem:interrupted"},
            {"title", "Job interrupted too often"},
            {"status", 500},
            {"detail", "the daemon stopped " + std::to_string(interruptions) +
                           " times while this job ran; a job that brings the daemon down each time it runs "
                           "is not run again"}};
}

// Estimated seconds left from the share done and the time since the job started: known once 0.1 % is done
// and a second has passed (before that the rate is mostly start-up).
double eta_seconds(const std::string& started_at, double fraction) {
    std::chrono::system_clock::time_point started;
    if (!parse_rfc3339(started_at, started)) return -1;
    const double elapsed = std::chrono::duration<double>(std::chrono::system_clock::now() - started).count();
    if (!(fraction >= 1e-3) || fraction >= 1 || elapsed < 1) return -1;
    return elapsed * (1 - fraction) / fraction;
}

}  // namespace

Store::Store(const std::filesystem::path& file)
    : db_(std::make_unique<sql::Connection>(file)),
      notifier_([this](const std::string& job_id) { return latest_event_seq(job_id); }, kEventFallbackPoll) {
    migrate(*db_);
}
Store::~Store() = default;

InsertResult Store::insert_job(const NewJob& j) {
    std::lock_guard lock(mutex_);
    sql::ImmediateTransaction tx(*db_);
    if (j.idempotency_key) {
        sql::Statement st(*db_, "SELECT id, request_hash FROM jobs WHERE idempotency_key = ?1");
        st.bind(1, *j.idempotency_key);
        if (st.step()) {
            const std::string id = st.text(0);
            const bool same = st.text(1) == j.request_hash;
            auto existing = select_job(*db_, id);
            return {same ? InsertOutcome::Replayed : InsertOutcome::KeyConflict,
                    existing.value_or(JobRecord{})};
        }
    }
    if (!j.child_key.empty() && !j.parent_id.empty()) {
        sql::Statement st(*db_, "SELECT id FROM jobs WHERE parent_id = ?1 AND child_key = ?2");
        st.bind(1, j.parent_id).bind(2, j.child_key);
        if (st.step()) {
            const std::string existing_id = st.text(0);
            return {InsertOutcome::Replayed, select_job(*db_, existing_id).value_or(JobRecord{})};
        }
    }
    const std::string id = new_job_id();
    sql::Statement st(
        *db_,
        "INSERT INTO jobs (id, kind, label, priority, status, job_json, resolved_parameters_json, "
        "parameter_set, parameter_set_revision, max_attempts, created_at, idempotency_key, "
        "request_hash, parent_id, resolved_dataset_json, child_key) VALUES (?1, ?2, ?3, ?4, 'queued', ?5, "
        "?6, "
        "?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15)");
    st.bind(1, id).bind(2, j.kind).bind(3, j.label).bind(4, j.priority).bind(5, j.job.dump());
    st.bind(6, j.resolved_parameters.dump());
    if (j.parameter_set.empty()) {
        st.bind_null(7).bind_null(8);
    } else {
        st.bind(7, j.parameter_set).bind(8, j.parameter_set_revision);
    }
    st.bind(9, j.max_attempts)
        .bind(10, now_rfc3339())
        .bind_optional(11, j.idempotency_key)
        .bind(12, j.request_hash);
    if (j.parent_id.empty())
        st.bind_null(13);
    else
        st.bind(13, j.parent_id);
    if (j.resolved_dataset.is_null())
        st.bind_null(14);
    else
        st.bind(14, j.resolved_dataset.dump());
    if (j.child_key.empty())
        st.bind_null(15);
    else
        st.bind(15, j.child_key);
    st.run();
    append_event_locked(id, "status", {{"status", kQueued}});
    auto created = select_job(*db_, id);
    tx.commit();
    return {InsertOutcome::Created, *created};
}

std::optional<JobRecord> Store::get_job(const std::string& id) {
    std::lock_guard lock(mutex_);
    return select_job(*db_, id);
}

std::vector<JobRecord> Store::list_jobs(const JobFilter& f) {
    std::lock_guard lock(mutex_);
    sql::Statement st(*db_, std::string("SELECT ") + kJobColumns +
                                " FROM jobs WHERE (?1 = '' OR status = ?1) AND (?2 = '' OR kind = ?2) AND "
                                "(?3 = '' OR label = ?3) AND (?4 = 0 OR created_seq < ?4) AND "
                                "(?6 = '' OR parent_id = ?6) ORDER BY created_seq DESC LIMIT ?5");
    st.bind(1, f.status)
        .bind(2, f.kind)
        .bind(3, f.label)
        .bind(4, f.before_seq)
        .bind(5, f.limit)
        .bind(6, f.parent_id);
    std::vector<JobRecord> out;
    while (st.step()) out.push_back(read_job(st));
    return out;
}

std::optional<JobRecord> Store::claim_next(const std::string& engine_version) {
    std::lock_guard lock(mutex_);
    sql::ImmediateTransaction tx(*db_);
    sql::Statement st(*db_,
                      "UPDATE jobs SET status = 'running', attempts = attempts + 1, started_at = ?1, "
                      "engine_version = ?2, progress_fraction = 0, progress_step = 0, progress_message = '', "
                      "progress_eta_s = NULL, runner = NULL, runner_handle = NULL "
                      "WHERE id = (SELECT id FROM jobs WHERE status = 'queued' AND NOT cancel_requested "
                      "ORDER BY priority DESC, COALESCE(queue_seq, created_seq) ASC, queue_seq IS NOT NULL, "
                      "created_seq ASC "
                      "LIMIT 1) "
                      "RETURNING id");
    st.bind(1, now_rfc3339()).bind(2, engine_version);
    if (!st.step()) return std::nullopt;
    const std::string id = st.text(0);
    st.run();
    auto job = select_job(*db_, id);
    append_event_locked(id, "status", {{"status", kRunning}, {"attempt", job->attempts}});
    tx.commit();
    return job;
}

void Store::update_progress(const std::string& id, double fraction, std::int64_t step,
                            const std::string& message) {
    std::lock_guard lock(mutex_);
    sql::ImmediateTransaction tx(*db_);
    double eta = -1;
    {
        sql::Statement started(*db_, "SELECT started_at FROM jobs WHERE id = ?1 AND status = 'running'");
        started.bind(1, id);
        if (started.step()) eta = eta_seconds(started.text(0), fraction);
    }
    sql::Statement st(*db_,
                      "UPDATE jobs SET progress_fraction = ?2, progress_step = ?3, progress_message = ?4, "
                      "progress_eta_s = ?5 WHERE id = ?1 AND status = 'running'");
    st.bind(1, id).bind(2, fraction).bind(3, step).bind(4, message);
    if (eta >= 0)
        st.bind(5, eta);
    else
        st.bind_null(5);
    st.run();
    json data = {{"fraction", fraction}, {"step", step}, {"message", message}};
    if (eta >= 0) data["eta_s"] = eta;
    append_event_locked(id, "progress", data);
    tx.commit();
}

void Store::finish_job(const std::string& id, const JobFinish& f) {
    std::lock_guard lock(mutex_);
    sql::ImmediateTransaction tx(*db_);
    sql::Statement st(*db_,
                      "UPDATE jobs SET status = ?2, finished_at = ?3, summary_json = ?4, curve_json = ?5, "
                      "problem_json = ?6, artifact_dir = ?7, progress_fraction = CASE WHEN ?2 = 'succeeded' "
                      "THEN 1 ELSE progress_fraction END WHERE id = ?1");
    st.bind(1, id).bind(2, f.status).bind(3, now_rfc3339());
    auto bind_json = [&](int i, const json& v) {
        if (v.is_null())
            st.bind_null(i);
        else
            st.bind(i, v.dump());
    };
    bind_json(4, f.summary);
    bind_json(5, f.curve);
    bind_json(6, f.problem);
    if (f.artifact_dir.empty())
        st.bind_null(7);
    else
        st.bind(7, f.artifact_dir);
    st.run();
    json data = {{"status", f.status}};
    if (!f.problem.is_null()) data["problem"] = f.problem;
    append_event_locked(id, "status", data);
    tx.commit();
}

void Store::requeue_interrupted(const std::string& id) {
    std::lock_guard lock(mutex_);
    sql::ImmediateTransaction tx(*db_);
    sql::Statement st(
        *db_,
        "UPDATE jobs SET status = 'queued', attempts = MAX(attempts - 1, 0), started_at = NULL, "
        "progress_fraction = 0, progress_step = 0, progress_message = '', progress_eta_s = NULL "
        "WHERE id = ?1 AND status = 'running'");
    st.bind(1, id).run();
    if (db_->changes() > 0)
        append_event_locked(id, "status", {{"status", kQueued}, {"reason", "daemon stopping"}});
    tx.commit();
}

std::vector<std::string> Store::cancel_descendants_locked(const std::string& id) {
    std::vector<std::pair<std::string, std::string>> open;  // id, status
    {
        sql::Statement st(*db_,
                          "WITH RECURSIVE d(id) AS (SELECT id FROM jobs WHERE parent_id = ?1 UNION "
                          "SELECT j.id FROM jobs j JOIN d ON j.parent_id = d.id) "
                          "SELECT jobs.id, jobs.status FROM jobs JOIN d ON jobs.id = d.id "
                          "WHERE jobs.status IN ('queued', 'running') ORDER BY jobs.created_seq");
        st.bind(1, id);
        while (st.step()) open.emplace_back(st.text(0), st.text(1));
    }
    std::vector<std::string> running;
    const std::string now = now_rfc3339();
    for (const auto& [child, status] : open) {
        if (status == kQueued) {
            sql::Statement st(*db_,
                              "UPDATE jobs SET status = 'cancelled', cancel_requested = 1, finished_at = ?2 "
                              "WHERE id = ?1");
            st.bind(1, child).bind(2, now).run();
            append_event_locked(child, "status",
                                {{"status", kCancelled}, {"reason", "parent " + id + " cancelled"}});
        } else {
            sql::Statement st(*db_, "UPDATE jobs SET cancel_requested = 1 WHERE id = ?1");
            st.bind(1, child).run();
            running.push_back(child);
        }
    }
    return running;
}

CancelOutcome Store::request_cancel(const std::string& id, std::vector<std::string>* running_descendants) {
    std::lock_guard lock(mutex_);
    sql::ImmediateTransaction tx(*db_);
    auto job = select_job(*db_, id);
    if (!job) return CancelOutcome::NotFound;
    if (is_terminal_status(job->status)) return CancelOutcome::AlreadyFinished;
    auto running = cancel_descendants_locked(id);
    if (running_descendants)
        running_descendants->insert(running_descendants->end(), running.begin(), running.end());
    if (job->status == kQueued) {
        sql::Statement st(*db_,
                          "UPDATE jobs SET status = 'cancelled', cancel_requested = 1, finished_at = ?2 "
                          "WHERE id = ?1");
        st.bind(1, id).bind(2, now_rfc3339()).run();
        append_event_locked(id, "status", {{"status", kCancelled}});
        tx.commit();
        return CancelOutcome::CancelledQueued;
    }
    sql::Statement st(*db_, "UPDATE jobs SET cancel_requested = 1 WHERE id = ?1");
    st.bind(1, id).run();
    tx.commit();
    return CancelOutcome::RequestedRunning;
}

std::vector<std::string> Store::cancel_descendants(const std::string& id) {
    std::lock_guard lock(mutex_);
    sql::ImmediateTransaction tx(*db_);
    auto running = cancel_descendants_locked(id);
    tx.commit();
    return running;
}

bool Store::cancel_requested(const std::string& id) {
    std::lock_guard lock(mutex_);
    sql::Statement st(*db_, "SELECT cancel_requested FROM jobs WHERE id = ?1");
    st.bind(1, id);
    return st.step() && st.integer(0) != 0;
}

std::optional<json> Store::curve(const std::string& id) {
    std::lock_guard lock(mutex_);
    sql::Statement st(*db_, "SELECT curve_json FROM jobs WHERE id = ?1 AND curve_json IS NOT NULL");
    st.bind(1, id);
    if (!st.step()) return std::nullopt;
    return json::parse(st.text(0), nullptr, false);
}

std::vector<JobRecord> Store::running_jobs() {
    std::lock_guard lock(mutex_);
    sql::Statement st(*db_, std::string("SELECT ") + kJobColumns +
                                " FROM jobs WHERE status = 'running' ORDER BY created_seq");
    std::vector<JobRecord> out;
    while (st.step()) out.push_back(read_job(st));
    return out;
}

void Store::set_runner(const std::string& id, const std::string& runner, const std::string& handle) {
    std::lock_guard lock(mutex_);
    sql::ImmediateTransaction tx(*db_);
    sql::Statement st(*db_,
                      "UPDATE jobs SET runner = ?2, runner_handle = ?3 WHERE id = ?1 AND status = 'running'");
    st.bind(1, id).bind(2, runner).bind(3, handle).run();
    tx.commit();
}

bool Store::requeue_lost(const std::string& id, const std::string& reason) {
    std::lock_guard lock(mutex_);
    sql::ImmediateTransaction tx(*db_);
    auto job = select_job(*db_, id);
    if (!job || job->status != kRunning) return false;
    bool requeued = false;
    if (job->attempts < job->max_attempts) {
        sql::Statement st(*db_,
                          "UPDATE jobs SET status = 'queued', started_at = NULL, progress_fraction = 0, "
                          "progress_step = 0, progress_message = '', progress_eta_s = NULL, runner = NULL, "
                          "runner_handle = NULL WHERE id = ?1");
        st.bind(1, id).run();
        append_event_locked(id, "status", {{"status", kQueued}, {"reason", reason}});
        requeued = true;
    } else {
        const json problem = {{"type", "urn:gmdem:problem:lost"},
                              {"title", "The job's runs were lost"},
                              {"status", 500},
                              {"detail", reason + "; " + std::to_string(job->attempts) + " attempts used"}};
        sql::Statement st(
            *db_, "UPDATE jobs SET status = 'failed', finished_at = ?2, problem_json = ?3 WHERE id = ?1");
        st.bind(1, id).bind(2, now_rfc3339()).bind(3, problem.dump()).run();
        append_event_locked(id, "status", {{"status", kFailed}, {"problem", problem}});
    }
    tx.commit();
    return requeued;
}

// A crash is not the job's fault: an interrupted run gives its attempt back (as a clean stop does) and counts
// as an interruption instead. Order: the interrupted jobs go behind every job queued before the restart (but
// ahead of those submitted after), so crashes close together interrupt different jobs rather than the same
// oldest ones each time, and a job that brings the daemon down lets the others run before it is tried again.
// They take the last place in the queue order; ties at that place go to the jobs never interrupted.
// The kMaxInterruptions-th interruption fails the job, so such a job cannot crash the daemon forever.
int Store::recover_interrupted_jobs(const std::vector<std::string>* only) {
    std::lock_guard lock(mutex_);
    sql::ImmediateTransaction tx(*db_);
    struct Interrupted {
        std::string id;
        bool cancel_requested;
        int interruptions;  // including this one
    };
    std::vector<Interrupted> running;
    {
        sql::Statement st(*db_,
                          "SELECT id, cancel_requested, interruptions + 1 FROM jobs WHERE status = 'running' "
                          "ORDER BY COALESCE(queue_seq, created_seq), queue_seq IS NOT NULL, created_seq");
        while (st.step()) {
            Interrupted j{st.text(0), st.integer(1) != 0, static_cast<int>(st.integer(2))};
            if (!only || std::find(only->begin(), only->end(), j.id) != only->end()) running.push_back(j);
        }
    }
    std::int64_t back_of_queue = 0;
    {
        sql::Statement st(*db_, "SELECT COALESCE(MAX(COALESCE(queue_seq, created_seq)), 0) + 1 FROM jobs");
        st.step();
        back_of_queue = st.integer(0);
    }
    const std::string now = now_rfc3339();
    for (const auto& j : running) {
        if (j.cancel_requested) {  // a cancel asked for before the crash is honoured now rather than run
                                   // again
            sql::Statement st(*db_,
                              "UPDATE jobs SET status = 'cancelled', finished_at = ?2, progress_eta_s = NULL "
                              "WHERE id = ?1");
            st.bind(1, j.id).bind(2, now).run();
            append_event_locked(j.id, "status", {{"status", kCancelled}});
        } else if (j.interruptions < kMaxInterruptions) {
            sql::Statement st(
                *db_,
                "UPDATE jobs SET status = 'queued', attempts = MAX(attempts - 1, 0), "
                "interruptions = ?2, queue_seq = ?3, started_at = NULL, progress_fraction = 0, "
                "progress_step = 0, progress_message = '', progress_eta_s = NULL, runner = NULL, "
                "runner_handle = NULL WHERE id = ?1");
            st.bind(1, j.id).bind(2, j.interruptions).bind(3, back_of_queue).run();
            append_event_locked(
                j.id, "status",
                {{"status", kQueued}, {"reason", "daemon restarted"}, {"interruptions", j.interruptions}});
        } else {
            const json problem = interrupted_problem(j.interruptions);
            sql::Statement st(*db_,
                              "UPDATE jobs SET status = 'failed', interruptions = ?4, finished_at = ?2, "
                              "problem_json = ?3, progress_eta_s = NULL WHERE id = ?1");
            st.bind(1, j.id).bind(2, now).bind(3, problem.dump()).bind(4, j.interruptions).run();
            append_event_locked(j.id, "status", {{"status", kFailed}, {"problem", problem}});
        }
    }
    tx.commit();
    return static_cast<int>(running.size());
}

std::vector<std::string> Store::running_job_ids() {
    std::lock_guard lock(mutex_);
    sql::Statement st(*db_, "SELECT id FROM jobs WHERE status = 'running' ORDER BY created_seq");
    std::vector<std::string> ids;
    while (st.step()) ids.push_back(st.text(0));
    return ids;
}

std::vector<StatusCount> Store::count_jobs() {
    std::lock_guard lock(mutex_);
    sql::Statement st(*db_,
                      "SELECT status, kind, COUNT(*) FROM jobs GROUP BY status, kind ORDER BY status, kind");
    std::vector<StatusCount> out;
    while (st.step()) out.push_back({st.text(0), st.text(1), st.integer(2)});
    return out;
}

std::int64_t Store::queue_depth() {
    std::lock_guard lock(mutex_);
    sql::Statement st(*db_, "SELECT COUNT(*) FROM jobs WHERE status = 'queued' AND NOT cancel_requested");
    st.step();
    return st.integer(0);
}

}  // namespace gmdem::server
