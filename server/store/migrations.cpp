#include "server/store/migrations.hpp"

#include <array>
#include <string>

namespace gmdem::server {

namespace {
constexpr std::array<const char*, 5> kMigrations = {
    // 1: jobs, parameter sets, events
    R"sql(
CREATE TABLE jobs (
  created_seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  kind TEXT NOT NULL,
  label TEXT NOT NULL DEFAULT '',
  priority INTEGER NOT NULL DEFAULT 0,
  status TEXT NOT NULL CHECK (status IN ('queued','running','succeeded','failed','cancelled')),
  job_json TEXT NOT NULL,
  resolved_parameters_json TEXT,
  parameter_set TEXT,
  parameter_set_revision INTEGER,
  attempts INTEGER NOT NULL DEFAULT 0,
  max_attempts INTEGER NOT NULL DEFAULT 3,
  progress_fraction REAL NOT NULL DEFAULT 0,
  progress_step INTEGER NOT NULL DEFAULT 0,
  progress_message TEXT NOT NULL DEFAULT '',
  created_at TEXT NOT NULL,
  started_at TEXT,
  finished_at TEXT,
  engine_version TEXT,
  summary_json TEXT,
  curve_json TEXT,
  artifact_dir TEXT,
  problem_json TEXT,
  idempotency_key TEXT UNIQUE,
  request_hash TEXT,
  cancel_requested INTEGER NOT NULL DEFAULT 0,
  parent_id TEXT REFERENCES jobs(id)
);
CREATE INDEX jobs_queue ON jobs(status, priority DESC, created_seq);
CREATE INDEX jobs_parent ON jobs(parent_id);
CREATE TABLE parameter_sets (
  name TEXT NOT NULL,
  revision INTEGER NOT NULL,
  description TEXT NOT NULL DEFAULT '',
  parameters_json TEXT NOT NULL,
  created_at TEXT NOT NULL,
  PRIMARY KEY (name, revision)
);
CREATE TABLE events (
  job_id TEXT NOT NULL REFERENCES jobs(id),
  seq INTEGER NOT NULL,
  time TEXT NOT NULL,
  type TEXT NOT NULL,
  data_json TEXT NOT NULL,
  PRIMARY KEY (job_id, seq)
);
)sql",
    // 2: measured datasets (immutable revisions, like parameter sets); the dataset a job was resolved to
    R"sql(
CREATE TABLE datasets (
  name TEXT NOT NULL,
  revision INTEGER NOT NULL,
  document_json TEXT NOT NULL,
  test_count INTEGER NOT NULL,
  created_at TEXT NOT NULL,
  PRIMARY KEY (name, revision)
);
ALTER TABLE jobs ADD COLUMN resolved_dataset_json TEXT;
)sql",
    // 3: child jobs (sweep, calibration) are found again by their parent and a key derived from the child
    // job,
    // so a parent that runs again after a crash reuses the children that already ran
    R"sql(
ALTER TABLE jobs ADD COLUMN child_key TEXT;
CREATE UNIQUE INDEX jobs_child_key ON jobs(parent_id, child_key) WHERE child_key IS NOT NULL;
)sql",
    // 4: a daemon crash is not the job's fault: interruptions are counted apart from attempts, and a job
    // requeued after a crash waits behind those queued before it (queue_seq; NULL = its created_seq). The
    // estimated time left of a running job.
    R"sql(
ALTER TABLE jobs ADD COLUMN interruptions INTEGER NOT NULL DEFAULT 0;
ALTER TABLE jobs ADD COLUMN queue_seq INTEGER;
ALTER TABLE jobs ADD COLUMN progress_eta_s REAL;
CREATE INDEX jobs_claim_order ON jobs(status, priority DESC, COALESCE(queue_seq, created_seq), created_seq);
)sql",
    // 5: which launcher runs a job's current attempt as a worker process ("local", "slurm") and its handle
    // there (a pid, a Slurm job id), so a restarted daemon re-attaches to runs that outlive it
    R"sql(
ALTER TABLE jobs ADD COLUMN runner TEXT;
ALTER TABLE jobs ADD COLUMN runner_handle TEXT;
)sql",
};

int user_version(sql::Connection& db) {
    sql::Statement st(db, "PRAGMA user_version");
    st.step();
    return static_cast<int>(st.integer(0));
}
}  // namespace

int schema_version_latest() {
    return static_cast<int>(kMigrations.size());
}

void migrate(sql::Connection& db) {
    for (;;) {
        sql::ImmediateTransaction tx(db);
        const int v = user_version(db);  // read inside the lock: two processes never migrate twice
        if (v > schema_version_latest())
            throw sql::StoreError("gmdem.sqlite has schema version " + std::to_string(v) +
                                  ", newer than this gmdemd knows (" +
                                  std::to_string(schema_version_latest()) + ")");
        if (v == schema_version_latest()) return;  // the transaction rolls back: nothing written
        db.exec(kMigrations[static_cast<std::size_t>(v)]);
        db.exec("PRAGMA user_version = " + std::to_string(v + 1));
        tx.commit();
    }
}

}  // namespace gmdem::server
