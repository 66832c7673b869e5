#include "job_store.h"

#include <algorithm>
#include <numeric>

#include "common/id_text.h"

namespace pipeflow::server {
namespace {

using sqlite::Statement;
using sqlite::Transaction;

// The attempts table under a name: the upgrade from version 2 builds it anew (its outcome gained 'released').
std::string attempts_table(std::string_view name) {
  return "CREATE TABLE " + std::string(name) + R"sql( (
  id INTEGER PRIMARY KEY,
  job_id INTEGER NOT NULL REFERENCES jobs(id),
  token TEXT NOT NULL UNIQUE,
  worker_id TEXT NOT NULL,
  lease_ms INTEGER NOT NULL,
  started_at INTEGER NOT NULL,
  lease_expires_at INTEGER NOT NULL,
  ended_at INTEGER,
  outcome TEXT CHECK (outcome IN ('succeeded', 'failed', 'lost', 'cancelled', 'released')),  -- NULL while it runs
  failure_reason TEXT
);
)sql";
}

// The submissions that carried a request id, so that a client's retry finds what its first try made.
constexpr std::string_view kSubmitRequestsTable = R"sql(
CREATE TABLE submit_requests (
  request_id TEXT PRIMARY KEY,
  job_id INTEGER REFERENCES jobs(id),
  sweep_id INTEGER REFERENCES sweeps(id),
  reused INTEGER NOT NULL,
  created_at INTEGER NOT NULL
);
)sql";

// Labels of jobs and of sweeps (a sweep's jobs carry its labels too, so that one filter finds them).
constexpr std::string_view kLabelTables = R"sql(
CREATE TABLE job_labels (
  job_id INTEGER NOT NULL REFERENCES jobs(id),
  key TEXT NOT NULL,
  value TEXT NOT NULL,
  PRIMARY KEY (job_id, key)
) WITHOUT ROWID;
CREATE TABLE sweep_labels (
  sweep_id INTEGER NOT NULL REFERENCES sweeps(id),
  key TEXT NOT NULL,
  value TEXT NOT NULL,
  PRIMARY KEY (sweep_id, key)
) WITHOUT ROWID;
CREATE INDEX job_labels_by_value ON job_labels(key, value);
CREATE UNIQUE INDEX sweeps_by_name ON sweeps(name) WHERE name IS NOT NULL;
CREATE INDEX jobs_by_name ON jobs(name) WHERE name IS NOT NULL;
)sql";

// The sweeps and jobs tables under a name: the upgrade to version 5 builds them anew. Their ids are
// AUTOINCREMENT, so that an erased job's or sweep's id is never given to another.
std::string sweeps_table(std::string_view name) {
  return "CREATE TABLE " + std::string(name) + R"sql( (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  spec_text TEXT NOT NULL,
  created_at INTEGER NOT NULL,
  name TEXT
);
)sql";
}

// The columns of jobs that version 4 has too.
constexpr std::string_view kVersion4JobColumns =
    "id, sweep_id, sweep_point, point_values, state, scene_text, resolved_text, code_version, scene_hash, "
    "failed_attempts, failure_reason, result_path, summary_json, result_of, latest_attempt, created_at, updated_at, "
    "checkpoint_path, checkpoint_step, checkpoint_time, releases, lost_workers";

std::string jobs_table(std::string_view name) {
  return "CREATE TABLE " + std::string(name) + R"sql( (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  sweep_id INTEGER REFERENCES sweeps(id),
  sweep_point INTEGER NOT NULL DEFAULT 0,
  point_values BLOB NOT NULL DEFAULT x'',
  state TEXT NOT NULL CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  scene_text TEXT NOT NULL,
  resolved_text TEXT NOT NULL,
  code_version TEXT NOT NULL,
  scene_hash INTEGER NOT NULL,
  failed_attempts INTEGER NOT NULL DEFAULT 0,
  failure_reason TEXT,
  result_path TEXT,
  summary_json TEXT,
  result_of INTEGER REFERENCES jobs(id),
  latest_attempt INTEGER REFERENCES attempts(id),
  created_at INTEGER NOT NULL,
  updated_at INTEGER NOT NULL,
  checkpoint_path TEXT,
  checkpoint_step INTEGER,
  checkpoint_time REAL,
  releases INTEGER NOT NULL DEFAULT 0,
  lost_workers INTEGER NOT NULL DEFAULT 0,
  name TEXT
);
)sql";
}

// The schema is sweeps_table, jobs_table, kSubmitRequestsTable, attempts_table, kLabelTables,
// kJobIndexes and kIndexes, which sets JobStore::kSchemaVersion. Times are milliseconds since the
// epoch. A job's latest_attempt stays set after the attempt ends, so that a late heartbeat or upload
// with its token finds out what became of it. point_values holds the caller's serialized axis values,
// scene_hash the hash's 64 bits, code_version the code identity that the hash covers and that claims
// take the queue by, checkpoint_* the newest checkpoint its attempts uploaded (a path under the data
// directory) until the job finishes; name is NULL when the client gave none.
constexpr std::string_view kJobIndexes = R"sql(
CREATE INDEX jobs_queued ON jobs(code_version, id) WHERE state = 'queued';
CREATE INDEX jobs_by_sweep ON jobs(sweep_id, state);
CREATE INDEX jobs_succeeded_by_hash ON jobs(scene_hash) WHERE state = 'succeeded';
CREATE INDEX jobs_with_checkpoint ON jobs(id) WHERE checkpoint_path IS NOT NULL;
)sql";
constexpr std::string_view kIndexes = R"sql(
CREATE INDEX attempts_running_by_lease ON attempts(lease_expires_at) WHERE outcome IS NULL;
PRAGMA user_version = 5;
)sql";

constexpr std::array<std::string_view, kJobStateCount> kStateNames = {"queued", "running", "succeeded", "failed",
                                                                      "cancelled"};

std::int64_t millis(Timestamp time) { return time.time_since_epoch().count(); }
Timestamp timestamp(std::int64_t millis) { return Timestamp(std::chrono::milliseconds(millis)); }

Status invalid_argument(std::string message) { return Status(StatusCode::invalid_argument, std::move(message)); }
Status failed_precondition(std::string message) { return Status(StatusCode::failed_precondition, std::move(message)); }
// An optional id as a parameter: NULL when absent.
template <class Id>
std::optional<std::int64_t> id_or_null(const std::optional<Id>& id) {
  return id ? std::optional(id->value) : std::nullopt;
}

std::string job_name(JobId job) { return "job " + to_string(job); }
std::string sweep_name(SweepId sweep) { return "sweep " + to_string(sweep); }

// 128 bits from SQLite's generator (seeded by the operating system), in hex.
std::string random_token() {
  unsigned char bytes[16];
  sqlite3_randomness(sizeof bytes, bytes);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string token;
  for (const unsigned char byte : bytes) {
    token += kHex[byte >> 4];
    token += kHex[byte & 0xf];
  }
  return token;
}

// Version 1 kept the scene hash as hex text, the axis values as "path=value" lines, and no resolved
// scene. Columns are added, filled by `upgrade` row by row, and put in the old ones' place (the table
// itself stays, so that the attempts' foreign keys hold throughout).
Status upgrade_from_version1(sqlite::Database& db, const JobStore::Upgrade& upgrade) {
  PIPEFLOW_RETURN_IF_ERROR(db.execute(R"sql(
      DROP INDEX jobs_succeeded_by_hash;
      ALTER TABLE jobs ADD COLUMN resolved_text TEXT NOT NULL DEFAULT '';
      ALTER TABLE jobs ADD COLUMN hash INTEGER NOT NULL DEFAULT 0;
      ALTER TABLE jobs ADD COLUMN axis_values BLOB NOT NULL DEFAULT x'';)sql"));
  PIPEFLOW_ASSIGN_OR_RETURN(auto old_jobs, db.prepare("SELECT id, scene_text, point_values FROM jobs ORDER BY id"));
  PIPEFLOW_ASSIGN_OR_RETURN(auto update, db.prepare(
      "UPDATE jobs SET resolved_text = :resolved, hash = :hash, axis_values = :values WHERE id = :id"));
  for (;;) {
    PIPEFLOW_ASSIGN_OR_RETURN(const bool row, old_jobs.step());
    if (!row) break;
    const JobId id{old_jobs.column<std::int64_t>(0)};
    auto upgraded = upgrade({old_jobs.column<std::string>(1), old_jobs.column<std::string>(2)});
    if (!upgraded.ok()) {
      return Status(upgraded.status().code(),
                    "upgrading " + job_name(id) + " from schema version 1: " + upgraded.status().message());
    }
    update.reset();
    PIPEFLOW_RETURN_IF_ERROR(update.bind(":resolved", upgraded->resolved_text)
                                 .bind(":hash", upgraded->hash)
                                 .bind(":values", sqlite::Blob{upgraded->point_values})
                                 .bind(":id", id.value)
                                 .run());
  }
  return db.execute(R"sql(
      ALTER TABLE jobs DROP COLUMN scene_hash;
      ALTER TABLE jobs RENAME COLUMN hash TO scene_hash;
      ALTER TABLE jobs DROP COLUMN point_values;
      ALTER TABLE jobs RENAME COLUMN axis_values TO point_values;
      CREATE INDEX jobs_succeeded_by_hash ON jobs(scene_hash) WHERE state = 'succeeded';
      PRAGMA user_version = 2;)sql");
}

// Version 2 kept no code identity: its jobs are of JobStore::kLegacyCodeVersion (the default below), as
// their hashes are. The queue's index leads with the identity, which claims select by.
// Version 3 also keeps each job's checkpoint and counts its releases, and an attempt may end released:
// the attempts table is built anew for its CHECK (SQLite cannot alter one), with the foreign keys off
// (JobStore::open) and checked before the commit.
Status upgrade_from_version2(sqlite::Database& db) {
  PIPEFLOW_RETURN_IF_ERROR(db.execute(R"sql(
      ALTER TABLE jobs ADD COLUMN code_version TEXT NOT NULL DEFAULT '0.1.0';
      DROP INDEX jobs_queued;
      CREATE INDEX jobs_queued ON jobs(code_version, id) WHERE state = 'queued';
      ALTER TABLE jobs ADD COLUMN checkpoint_path TEXT;
      ALTER TABLE jobs ADD COLUMN checkpoint_step INTEGER;
      ALTER TABLE jobs ADD COLUMN checkpoint_time REAL;
      ALTER TABLE jobs ADD COLUMN releases INTEGER NOT NULL DEFAULT 0;
      CREATE INDEX jobs_with_checkpoint ON jobs(id) WHERE checkpoint_path IS NOT NULL;)sql"));
  PIPEFLOW_RETURN_IF_ERROR(db.execute(attempts_table("attempts_v3") + R"sql(
      INSERT INTO attempts_v3 (id, job_id, token, worker_id, lease_ms, started_at, lease_expires_at, ended_at,
                               outcome, failure_reason)
      SELECT id, job_id, token, worker_id, lease_ms, started_at, lease_expires_at, ended_at, outcome, failure_reason
      FROM attempts;
      DROP TABLE attempts;
      ALTER TABLE attempts_v3 RENAME TO attempts;
      CREATE INDEX attempts_running_by_lease ON attempts(lease_expires_at) WHERE outcome IS NULL;
      PRAGMA user_version = 3;)sql"));
  PIPEFLOW_ASSIGN_OR_RETURN(auto violations, db.prepare("PRAGMA foreign_key_check"));
  PIPEFLOW_ASSIGN_OR_RETURN(const bool any, violations.step());
  if (any) return Status(StatusCode::internal, "the upgrade to schema version 3 broke a foreign key");
  return Status();
}

// Version 4 counts the workers each job lost, and remembers the request ids of submissions.
Status upgrade_from_version3(sqlite::Database& db) {
  return db.execute(R"sql(
      ALTER TABLE jobs ADD COLUMN lost_workers INTEGER NOT NULL DEFAULT 0;)sql" + std::string(kSubmitRequestsTable) +
                    "PRAGMA user_version = 4;");
}

// Version 5 names jobs and sweeps and labels them, and erases them: their tables are built anew for
// AUTOINCREMENT ids (SQLite cannot alter a key), with the foreign keys off (JobStore::open) and checked
// before the commit.
Status upgrade_from_version4(sqlite::Database& db) {
  const std::string columns(kVersion4JobColumns);
  PIPEFLOW_RETURN_IF_ERROR(db.execute(
      sweeps_table("sweeps_v5") + "INSERT INTO sweeps_v5 (id, spec_text, created_at) SELECT id, spec_text, created_at "
      "FROM sweeps; DROP TABLE sweeps; ALTER TABLE sweeps_v5 RENAME TO sweeps;" + jobs_table("jobs_v5") +
      "INSERT INTO jobs_v5 (" + columns + ") SELECT " + columns + " FROM jobs; DROP TABLE jobs; "
      "ALTER TABLE jobs_v5 RENAME TO jobs;" + std::string(kJobIndexes) + std::string(kLabelTables) +
      "PRAGMA user_version = 5;"));
  PIPEFLOW_ASSIGN_OR_RETURN(auto violations, db.prepare("PRAGMA foreign_key_check"));
  PIPEFLOW_ASSIGN_OR_RETURN(const bool any, violations.step());
  if (any) return Status(StatusCode::internal, "the upgrade to schema version 5 broke a foreign key");
  return Status();
}

// Labels travel out of SQLite as one text, each label "key US value", separated by RS; neither
// character is allowed in a label.
constexpr char kUnitSeparator = '\x1f';
constexpr char kRecordSeparator = '\x1e';

std::string labels_query(std::string_view table, std::string_view owner_column, std::string_view owner) {
  return "(SELECT group_concat(key || char(31) || value, char(30)) FROM " + std::string(table) + " WHERE " +
         std::string(owner_column) + " = " + std::string(owner) + ")";
}

Labels parse_labels(const std::optional<std::string>& text) {
  Labels labels;
  if (!text) return labels;
  std::string_view rest = *text;
  for (;;) {
    const std::string_view label = rest.substr(0, rest.find(kRecordSeparator));
    const auto separator = label.find(kUnitSeparator);
    if (separator != std::string_view::npos)
      labels.emplace_back(std::string(label.substr(0, separator)), std::string(label.substr(separator + 1)));
    if (label.size() == rest.size()) break;
    rest.remove_prefix(label.size() + 1);
  }
  std::sort(labels.begin(), labels.end());
  return labels;
}

// A filter's labels as SQL: one condition per label, on the labels of the row named by `owner`, bound by
// bind_label_filter.
std::string label_filter(const Labels& labels, std::string_view table, std::string_view owner_column,
                         std::string_view owner) {
  std::string sql;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const std::string n = std::to_string(i);
    sql += " AND EXISTS (SELECT 1 FROM " + std::string(table) + " WHERE " + std::string(owner_column) + " = " +
           std::string(owner) + " AND key = :key" + n + " AND value = :value" + n + ")";
  }
  return sql;
}

void bind_label_filter(Statement& query, const Labels& labels) {
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const std::string n = std::to_string(i);
    query.bind(":key" + n, labels[i].first).bind(":value" + n, labels[i].second);
  }
}

// Gives the job or sweep `owner` of `table` its labels.
Status insert_labels(Statement& insert, std::int64_t owner, const Labels& labels) {
  for (const auto& [key, value] : labels) {
    insert.reset();
    PIPEFLOW_RETURN_IF_ERROR(insert.bind(":owner", owner).bind(":key", key).bind(":value", value).run());
  }
  return Status();
}

const std::string kSelectJob = R"sql(
SELECT j.id, j.sweep_id, j.state, j.scene_text, j.scene_hash, j.failed_attempts, j.failure_reason,
       j.result_path, j.summary_json, j.result_of, a.worker_id,
       CASE WHEN a.outcome IS NULL THEN a.lease_expires_at END, j.created_at, j.updated_at,
       j.sweep_point, j.point_values, a.started_at, j.resolved_text, j.code_version, j.checkpoint_path,
       j.checkpoint_step, j.checkpoint_time, j.releases, j.lost_workers, j.name, )sql" +
                               labels_query("job_labels", "job_id", "j.id") + R"sql(
FROM jobs j LEFT JOIN attempts a ON a.id = j.latest_attempt
)sql";

// One row of kSelectJob.
Result<Job> read_job(const Statement& row) {
  const auto state = std::find(kStateNames.begin(), kStateNames.end(), row.column<std::string>(2));
  if (state == kStateNames.end()) {
    return Status(StatusCode::internal, "unknown job state '" + row.column<std::string>(2) + "' in the database");
  }
  Job job;
  job.id = JobId{row.column<std::int64_t>(0)};
  if (const auto sweep = row.column<std::optional<std::int64_t>>(1)) job.sweep = SweepId{*sweep};
  job.state = static_cast<JobState>(state - kStateNames.begin());
  job.scene_text = row.column<std::string>(3);
  job.resolved_text = row.column<std::string>(17);
  job.code_version = row.column<std::string>(18);
  job.scene_hash = row.column<std::uint64_t>(4);
  job.failed_attempts = row.column<int>(5);
  job.failure_reason = row.column<std::optional<std::string>>(6);
  job.result_path = row.column<std::optional<std::string>>(7);
  job.summary_json = row.column<std::optional<std::string>>(8);
  if (const auto result_of = row.column<std::optional<std::int64_t>>(9)) job.result_of = JobId{*result_of};
  job.worker_id = row.column<std::optional<std::string>>(10);
  if (const auto lease = row.column<std::optional<std::int64_t>>(11)) job.lease_expires_at = timestamp(*lease);
  job.created_at = timestamp(row.column<std::int64_t>(12));
  job.updated_at = timestamp(row.column<std::int64_t>(13));
  job.sweep_point = row.column<std::int64_t>(14);
  job.point_values = row.column<sqlite::Blob>(15).bytes;
  if (const auto started = row.column<std::optional<std::int64_t>>(16)) job.started_at = timestamp(*started);
  job.checkpoint_path = row.column<std::optional<std::string>>(19);
  job.checkpoint_step = row.column<std::optional<std::int64_t>>(20);
  job.checkpoint_time = row.column<std::optional<double>>(21).value_or(0);
  job.releases = row.column<int>(22);
  job.lost_workers = row.column<int>(23);
  job.name = row.column<std::optional<std::string>>(24);
  job.labels = parse_labels(row.column<std::optional<std::string>>(25));
  return job;
}

const std::string kSelectSweep = "SELECT s.id, s.spec_text, s.created_at, s.name, " +
                                 labels_query("sweep_labels", "sweep_id", "s.id") + " FROM sweeps s";

// One row of kSelectSweep, without its job counts (add_job_counts).
Sweep read_sweep(const Statement& row) {
  return Sweep{.id = SweepId{row.column<std::int64_t>(0)},
               .spec_text = row.column<std::string>(1),
               .created_at = timestamp(row.column<std::int64_t>(2)),
               .name = row.column<std::optional<std::string>>(3),
               .labels = parse_labels(row.column<std::optional<std::string>>(4))};
}

// Each sweep's jobs counted by state, in one query for all of them, by the index on the jobs' sweep:
// `sweeps` in ascending order of id, as a page of them is. Their ids go in as one JSON array, so that a
// filtered page whose sweeps lie far apart reads only their jobs, not those of every sweep in between.
Status add_job_counts(sqlite::Database& db, std::vector<Sweep>& sweeps) {
  if (sweeps.empty()) return Status();
  PIPEFLOW_ASSIGN_OR_RETURN(auto counts, db.prepare(R"sql(
      SELECT sweep_id, state, count(*) FROM jobs WHERE sweep_id IN (SELECT value FROM json_each(:ids))
      GROUP BY sweep_id, state)sql"));
  std::string ids = "[";
  for (const Sweep& sweep : sweeps) {
    if (ids.size() > 1) ids += ',';
    ids += std::to_string(sweep.id.value);
  }
  counts.bind(":ids", ids + "]");
  for (;;) {
    PIPEFLOW_ASSIGN_OR_RETURN(const bool has_row, counts.step());
    if (!has_row) return Status();
    const std::int64_t id = counts.column<std::int64_t>(0);
    const auto sweep = std::lower_bound(sweeps.begin(), sweeps.end(), id,
                                        [](const Sweep& s, std::int64_t value) { return s.id.value < value; });
    const auto state = std::find(kStateNames.begin(), kStateNames.end(), counts.column<std::string>(1));
    if (sweep == sweeps.end() || sweep->id.value != id || state == kStateNames.end()) continue;
    sweep->job_counts[state - kStateNames.begin()] = counts.column<std::int64_t>(2);
  }
}

struct StoredResult {
  JobId job;
  std::string result_path;
  std::string summary_json;
};

// Finds stored results by scene hash and inserts jobs: submit() and create_sweep() share it, and a
// sweep prepares its two statements once for all its jobs.
class JobInserter {
 public:
  static Result<JobInserter> prepare(sqlite::Database& db) {
    PIPEFLOW_ASSIGN_OR_RETURN(auto find, db.prepare(R"sql(
        SELECT id, result_path, summary_json FROM jobs WHERE scene_hash = :hash AND state = 'succeeded'
        ORDER BY id LIMIT 1)sql"));
    PIPEFLOW_ASSIGN_OR_RETURN(auto insert, db.prepare(R"sql(
        INSERT INTO jobs (sweep_id, sweep_point, point_values, state, scene_text, resolved_text, code_version,
                          scene_hash, result_path, summary_json, result_of, created_at, updated_at, name)
        VALUES (:sweep, :point, :values, :state, :text, :resolved, :code, :hash, :result_path, :summary_json,
                :result_of, :now, :now, :name))sql"));
    PIPEFLOW_ASSIGN_OR_RETURN(auto label, db.prepare(
        "INSERT INTO job_labels (job_id, key, value) VALUES (:owner, :key, :value)"));
    return JobInserter(db, std::move(find), std::move(insert), std::move(label));
  }

  Result<std::optional<StoredResult>> find_result(std::uint64_t scene_hash) {
    find_.reset();
    PIPEFLOW_ASSIGN_OR_RETURN(const bool found, find_.bind(":hash", scene_hash).step());
    if (!found) return std::optional<StoredResult>();
    return std::optional(
        StoredResult{JobId{find_.column<std::int64_t>(0)}, find_.column<std::string>(1), find_.column<std::string>(2)});
  }

  // A queued job, or with a stored result a succeeded one that refers to it.
  Result<JobId> insert(const SceneToRun& scene, std::optional<SweepId> sweep, const std::optional<StoredResult>& stored,
                       Timestamp now, const Naming& naming) {
    if (scene.resolved_text.empty()) return invalid_argument("the resolved scene is empty");
    if (scene.code_version.empty()) return invalid_argument("the code version is empty");
    insert_.reset();
    insert_.bind(":sweep", id_or_null(sweep))
        .bind(":point", scene.sweep_point)
        .bind(":values", sqlite::Blob{scene.point_values})
        .bind(":state", kStateNames[static_cast<int>(stored ? JobState::succeeded : JobState::queued)])
        .bind(":text", scene.text)
        .bind(":resolved", scene.resolved_text)
        .bind(":code", scene.code_version)
        .bind(":hash", scene.hash)
        .bind(":now", millis(now))
        .bind(":name", naming.name);
    if (stored) {
      insert_.bind(":result_path", stored->result_path)
          .bind(":summary_json", stored->summary_json)
          .bind(":result_of", stored->job.value);
    }
    PIPEFLOW_RETURN_IF_ERROR(insert_.run());
    const JobId job{db_->last_insert_rowid()};
    PIPEFLOW_RETURN_IF_ERROR(insert_labels(label_, job.value, naming.labels));
    return job;
  }

 private:
  JobInserter(sqlite::Database& db, Statement find, Statement insert, Statement label)
      : db_(&db), find_(std::move(find)), insert_(std::move(insert)), label_(std::move(label)) {}
  sqlite::Database* db_;
  Statement find_;
  Statement insert_;
  Statement label_;
};

// An attempt of a job, found by its token.
struct Attempt {
  std::int64_t id = 0;
  std::optional<std::string> outcome;  // empty while it runs
  std::chrono::milliseconds lease{};
  Timestamp lease_expires_at;
};

Result<Attempt> find_attempt(sqlite::Database& db, JobId job, std::string_view token) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto query, db.prepare(R"sql(
      SELECT a.id, a.outcome, a.lease_ms, a.lease_expires_at
      FROM jobs j LEFT JOIN attempts a ON a.job_id = j.id AND a.token = :token WHERE j.id = :job)sql"));
  PIPEFLOW_ASSIGN_OR_RETURN(const bool job_exists, query.bind(":token", token).bind(":job", job.value).step());
  if (!job_exists) return Status(StatusCode::not_found, "no " + job_name(job));
  if (!query.column<std::optional<std::int64_t>>(0)) {
    return Status(StatusCode::aborted, "the token is not that of an attempt at " + job_name(job));
  }
  return Attempt{query.column<std::int64_t>(0), query.column<std::optional<std::string>>(1),
                 std::chrono::milliseconds(query.column<std::int64_t>(2)), timestamp(query.column<std::int64_t>(3))};
}

// Refuses a heartbeat or upload for an attempt that has ended.
Status refuse_ended(JobId job, const std::string& outcome) {
  if (outcome == "cancelled") return failed_precondition(job_name(job) + " was cancelled");
  return Status(StatusCode::aborted, "stale token: this attempt at " + job_name(job) + " has ended (" + outcome +
                                         "); the job has moved on without it");
}

Status end_attempt(sqlite::Database& db, std::int64_t attempt, std::string_view outcome,
                   std::optional<std::string_view> failure_reason, Timestamp now) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto update, db.prepare(R"sql(
      UPDATE attempts SET outcome = :outcome, failure_reason = :reason, ended_at = :now WHERE id = :attempt)sql"));
  return update.bind(":outcome", outcome)
      .bind(":reason", failure_reason)
      .bind(":now", millis(now))
      .bind(":attempt", attempt)
      .run();
}

// cancel_selected() and retry_selected() change one job or every job of one sweep: the other id is
// empty, and NULL matches nothing. They return how many jobs changed.
Result<int> cancel_selected(sqlite::Database& db, std::optional<JobId> job, std::optional<SweepId> sweep,
                            Timestamp now) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto end_attempts, db.prepare(R"sql(
      UPDATE attempts SET outcome = 'cancelled', ended_at = :now
      WHERE outcome IS NULL AND id IN (SELECT latest_attempt FROM jobs
                                       WHERE (id = :job OR sweep_id = :sweep) AND state = 'running'))sql"));
  PIPEFLOW_RETURN_IF_ERROR(
      end_attempts.bind(":now", millis(now)).bind(":job", id_or_null(job)).bind(":sweep", id_or_null(sweep)).run());
  PIPEFLOW_ASSIGN_OR_RETURN(auto cancel, db.prepare(R"sql(
      UPDATE jobs SET state = 'cancelled', updated_at = :now
      WHERE (id = :job OR sweep_id = :sweep) AND state IN ('queued', 'running'))sql"));
  PIPEFLOW_RETURN_IF_ERROR(
      cancel.bind(":now", millis(now)).bind(":job", id_or_null(job)).bind(":sweep", id_or_null(sweep)).run());
  return db.changes();
}

Result<int> retry_selected(sqlite::Database& db, std::optional<JobId> job, std::optional<SweepId> sweep,
                           Timestamp now) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto retry, db.prepare(R"sql(
      UPDATE jobs SET state = 'queued', failed_attempts = 0, lost_workers = 0, failure_reason = NULL,
                      result_path = NULL, updated_at = :now
      WHERE (id = :job OR sweep_id = :sweep) AND state IN ('failed', 'cancelled'))sql"));
  PIPEFLOW_RETURN_IF_ERROR(
      retry.bind(":now", millis(now)).bind(":job", id_or_null(job)).bind(":sweep", id_or_null(sweep)).run());
  return db.changes();
}

// erase(): removes one job or every job of one sweep, selected as cancel_selected() selects them, with
// their attempts, labels and request ids; returns them with the files that no remaining job names.
Result<Erased> erase_selected(sqlite::Database& db, std::optional<JobId> job, std::optional<SweepId> sweep, bool force,
                              Timestamp now) {
  // The jobs' own table tests the predicate; the tables that name jobs take their ids.
  const std::string is_selected = "(id = :job OR sweep_id = :sweep)";
  const std::string selected = "SELECT id FROM jobs WHERE " + is_selected;
  const auto prepare = [&](const std::string& sql) -> Result<Statement> {
    PIPEFLOW_ASSIGN_OR_RETURN(auto statement, db.prepare(sql));
    statement.bind(":job", id_or_null(job)).bind(":sweep", id_or_null(sweep));
    return statement;
  };
  PIPEFLOW_ASSIGN_OR_RETURN(auto unfinished,
                            prepare("SELECT count(*) FROM jobs WHERE " + is_selected +
                                    " AND state IN ('queued', 'running')"));
  PIPEFLOW_RETURN_IF_ERROR(unfinished.step());
  if (const auto count = unfinished.column<std::int64_t>(0); count > 0) {
    if (!force) {
      const std::string what = job ? job_name(*job) + " is queued or running"
                                   : sweep_name(*sweep) + " has " + std::to_string(count) + " queued or running jobs";
      return failed_precondition(what + ": cancel it first, or force the removal, which cancels it");
    }
    PIPEFLOW_RETURN_IF_ERROR(cancel_selected(db, job, sweep, now));
  }

  Erased erased;
  std::vector<std::string> results;
  PIPEFLOW_ASSIGN_OR_RETURN(auto files, prepare("SELECT id, result_path, checkpoint_path FROM jobs WHERE " +
                                                is_selected + " ORDER BY id"));
  for (;;) {
    PIPEFLOW_ASSIGN_OR_RETURN(const bool has_row, files.step());
    if (!has_row) break;
    erased.jobs.push_back(JobId{files.column<std::int64_t>(0)});
    if (auto result = files.column<std::optional<std::string>>(1)) results.push_back(std::move(*result));
    if (auto checkpoint = files.column<std::optional<std::string>>(2)) erased.files.push_back(std::move(*checkpoint));
  }
  // Jobs and attempts name each other: the jobs let go of their attempts before the attempts go.
  for (const std::string& sql : {"UPDATE jobs SET result_of = NULL WHERE result_of IN (" + selected + ")",
                                 "UPDATE jobs SET latest_attempt = NULL WHERE " + is_selected,
                                 "DELETE FROM attempts WHERE job_id IN (" + selected + ")",
                                 "DELETE FROM job_labels WHERE job_id IN (" + selected + ")",
                                 "DELETE FROM submit_requests WHERE job_id IN (" + selected + ")",
                                 "DELETE FROM jobs WHERE " + is_selected}) {
    PIPEFLOW_ASSIGN_OR_RETURN(auto statement, prepare(sql));
    PIPEFLOW_RETURN_IF_ERROR(statement.run());
  }
  // A result file goes with the last job that names it (reused results are named by several).
  std::sort(results.begin(), results.end());
  results.erase(std::unique(results.begin(), results.end()), results.end());
  PIPEFLOW_ASSIGN_OR_RETURN(auto still_named, db.prepare("SELECT 1 FROM jobs WHERE result_path = :path LIMIT 1"));
  for (std::string& result : results) {
    still_named.reset();
    PIPEFLOW_ASSIGN_OR_RETURN(const bool named, still_named.bind(":path", result).step());
    if (!named) erased.files.push_back(std::move(result));
  }
  return erased;
}

// The text of every row of a query of one column.
Result<std::vector<std::string>> column_values(sqlite::Database& db, std::string_view sql) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto query, db.prepare(sql));
  std::vector<std::string> values;
  for (;;) {
    PIPEFLOW_ASSIGN_OR_RETURN(const bool has_row, query.step());
    if (!has_row) return values;
    values.push_back(query.column<std::string>(0));
  }
}

// How long a submission's request id is remembered: a client's retries come within minutes.
constexpr std::chrono::hours kRequestMemory{24};

// What the submission of request_id made, if it came within kRequestMemory of now (older ones are
// forgotten here).
struct EarlierRequest {
  std::optional<JobId> job;
  std::optional<SweepId> sweep;
  bool reused = false;
};
Result<std::optional<EarlierRequest>> find_request(sqlite::Database& db, std::string_view request_id, Timestamp now) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto forget, db.prepare("DELETE FROM submit_requests WHERE created_at < :oldest"));
  PIPEFLOW_RETURN_IF_ERROR(forget.bind(":oldest", millis(now - kRequestMemory)).run());
  PIPEFLOW_ASSIGN_OR_RETURN(auto query, db.prepare(
      "SELECT job_id, sweep_id, reused FROM submit_requests WHERE request_id = :id"));
  PIPEFLOW_ASSIGN_OR_RETURN(const bool found, query.bind(":id", request_id).step());
  if (!found) return std::optional<EarlierRequest>();
  EarlierRequest earlier;
  if (const auto job = query.column<std::optional<std::int64_t>>(0)) earlier.job = JobId{*job};
  if (const auto sweep = query.column<std::optional<std::int64_t>>(1)) earlier.sweep = SweepId{*sweep};
  earlier.reused = query.column<int>(2) != 0;
  return std::optional(earlier);
}

Status record_request(sqlite::Database& db, std::string_view request_id, const EarlierRequest& made, Timestamp now) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto insert, db.prepare(R"sql(
      INSERT INTO submit_requests (request_id, job_id, sweep_id, reused, created_at)
      VALUES (:id, :job, :sweep, :reused, :now))sql"));
  return insert.bind(":id", request_id)
      .bind(":job", id_or_null(made.job))
      .bind(":sweep", id_or_null(made.sweep))
      .bind(":reused", made.reused ? 1 : 0)
      .bind(":now", millis(now))
      .run();
}

}  // namespace

// The letter is put in front by insert, not by operator+ (whose inlining GCC 12 misreads: -Wrestrict).
std::string to_string(JobId job) { return std::to_string(job.value).insert(0, 1, 'j'); }
std::string to_string(SweepId sweep) { return std::to_string(sweep.value).insert(0, 1, 's'); }
std::optional<JobId> parse_job_id(std::string_view text) {
  const auto value = id_number(text, 'j');
  return value ? std::optional(JobId{*value}) : std::nullopt;
}
std::optional<SweepId> parse_sweep_id(std::string_view text) {
  const auto value = id_number(text, 's');
  return value ? std::optional(SweepId{*value}) : std::nullopt;
}

std::string_view to_string(JobState state) { return kStateNames[static_cast<int>(state)]; }

bool is_finished(JobState state) {
  return state == JobState::succeeded || state == JobState::failed || state == JobState::cancelled;
}

std::int64_t Sweep::job_count() const { return std::accumulate(job_counts.begin(), job_counts.end(), std::int64_t{0}); }

Result<JobStore> JobStore::open(const std::filesystem::path& path, const Options& options) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto db, sqlite::Database::open(path, {.synchronous = options.synchronous,
                                                                   .busy_timeout = options.busy_timeout}));
  // In one transaction, so that two processes opening an empty file cannot both create the schema; with
  // the foreign keys off meanwhile (they cannot change inside it), so that an upgrade may rebuild a table.
  PIPEFLOW_RETURN_IF_ERROR(db.execute("PRAGMA foreign_keys = OFF"));
  PIPEFLOW_ASSIGN_OR_RETURN(auto transaction, Transaction::begin_immediate(db));
  PIPEFLOW_ASSIGN_OR_RETURN(auto version_query, db.prepare("PRAGMA user_version"));
  PIPEFLOW_RETURN_IF_ERROR(version_query.step());
  const int version = version_query.column<int>(0);
  version_query.reset();  // a statement in progress would lock the schema against the upgrade
  if (version == 0) {
    PIPEFLOW_ASSIGN_OR_RETURN(auto tables, db.prepare("SELECT count(*) FROM sqlite_schema"));
    PIPEFLOW_RETURN_IF_ERROR(tables.step());
    if (tables.column<int>(0) != 0) {
      return failed_precondition(path.string() + " is not a pipeflow database: it has tables but no schema version");
    }
    PIPEFLOW_RETURN_IF_ERROR(db.execute(sweeps_table("sweeps") + jobs_table("jobs") +
                                        std::string(kSubmitRequestsTable) + attempts_table("attempts") +
                                        std::string(kLabelTables) + std::string(kJobIndexes) +
                                        std::string(kIndexes)));
  } else if (version >= 1 && version < kSchemaVersion && (version > 1 || options.upgrade_version1)) {
    if (version == 1) PIPEFLOW_RETURN_IF_ERROR(upgrade_from_version1(db, options.upgrade_version1));
    if (version <= 2) PIPEFLOW_RETURN_IF_ERROR(upgrade_from_version2(db));
    if (version <= 3) PIPEFLOW_RETURN_IF_ERROR(upgrade_from_version3(db));
    PIPEFLOW_RETURN_IF_ERROR(upgrade_from_version4(db));
  } else if (version != kSchemaVersion) {
    return failed_precondition(path.string() + " has schema version " + std::to_string(version) +
                               "; this build reads version " + std::to_string(kSchemaVersion) +
                               (version > kSchemaVersion ? " (the database is from a newer pipeflow)" : ""));
  }
  PIPEFLOW_RETURN_IF_ERROR(transaction.commit());
  PIPEFLOW_RETURN_IF_ERROR(db.execute("PRAGMA foreign_keys = ON"));
  return JobStore(std::move(db), options);
}

Result<Submitted> JobStore::submit(const SceneToRun& scene, std::optional<SweepId> sweep, bool force, Timestamp now,
                                   std::string_view request_id, const Naming& naming) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto transaction, Transaction::begin_immediate(db_));
  if (!request_id.empty()) {
    PIPEFLOW_ASSIGN_OR_RETURN(const auto earlier, find_request(db_, request_id, now));
    if (earlier && earlier->job) {
      PIPEFLOW_ASSIGN_OR_RETURN(auto job, get(*earlier->job));
      return Submitted{std::move(job), earlier->reused};
    }
    if (earlier) return invalid_argument("request_id " + std::string(request_id) + " was that of a sweep");
  }
  if (sweep) PIPEFLOW_RETURN_IF_ERROR(get(*sweep));
  PIPEFLOW_ASSIGN_OR_RETURN(auto inserter, JobInserter::prepare(db_));
  std::optional<StoredResult> stored;
  if (!force) {
    PIPEFLOW_ASSIGN_OR_RETURN(stored, inserter.find_result(scene.hash));
  }
  JobId id;
  if (stored) {
    id = stored->job;
  } else {
    PIPEFLOW_ASSIGN_OR_RETURN(id, inserter.insert(scene, sweep, std::nullopt, now, naming));
  }
  if (!request_id.empty()) {
    const EarlierRequest request{.job = id, .sweep = std::nullopt, .reused = stored.has_value()};
    PIPEFLOW_RETURN_IF_ERROR(record_request(db_, request_id, request, now));
  }
  PIPEFLOW_ASSIGN_OR_RETURN(auto job, get(id));
  PIPEFLOW_RETURN_IF_ERROR(transaction.commit());
  return Submitted{std::move(job), stored.has_value()};
}

Result<Sweep> JobStore::create_sweep(std::string_view spec_text, std::span<const SceneToRun> scenes, bool force,
                                     Timestamp now, std::string_view request_id, const Naming& naming) {
  if (scenes.empty()) return invalid_argument("a sweep needs at least one scene");
  PIPEFLOW_ASSIGN_OR_RETURN(auto transaction, Transaction::begin_immediate(db_));
  if (!request_id.empty()) {
    PIPEFLOW_ASSIGN_OR_RETURN(const auto earlier, find_request(db_, request_id, now));
    if (earlier && earlier->sweep) return get(*earlier->sweep);
    if (earlier) return invalid_argument("request_id " + std::string(request_id) + " was that of a job");
  }
  if (naming.name) {
    PIPEFLOW_ASSIGN_OR_RETURN(auto same_name, db_.prepare("SELECT id FROM sweeps WHERE name = :name"));
    PIPEFLOW_ASSIGN_OR_RETURN(const bool taken, same_name.bind(":name", *naming.name).step());
    if (taken) {
      return failed_precondition("the name " + *naming.name + " is that of " +
                                 sweep_name(SweepId{same_name.column<std::int64_t>(0)}) +
                                 ": a sweep's name is unique");
    }
  }
  PIPEFLOW_ASSIGN_OR_RETURN(auto insert_sweep, db_.prepare(
      "INSERT INTO sweeps (spec_text, created_at, name) VALUES (:spec, :now, :name)"));
  PIPEFLOW_RETURN_IF_ERROR(
      insert_sweep.bind(":spec", spec_text).bind(":now", millis(now)).bind(":name", naming.name).run());
  const SweepId sweep{db_.last_insert_rowid()};
  PIPEFLOW_ASSIGN_OR_RETURN(auto insert_label, db_.prepare(
      "INSERT INTO sweep_labels (sweep_id, key, value) VALUES (:owner, :key, :value)"));
  PIPEFLOW_RETURN_IF_ERROR(insert_labels(insert_label, sweep.value, naming.labels));
  PIPEFLOW_ASSIGN_OR_RETURN(auto inserter, JobInserter::prepare(db_));
  const Naming job_naming{.labels = naming.labels};
  for (const SceneToRun& scene : scenes) {
    std::optional<StoredResult> stored;
    if (!force) {
      PIPEFLOW_ASSIGN_OR_RETURN(stored, inserter.find_result(scene.hash));
    }
    PIPEFLOW_RETURN_IF_ERROR(inserter.insert(scene, sweep, stored, now, job_naming));
  }
  if (!request_id.empty()) {
    const EarlierRequest request{.job = std::nullopt, .sweep = sweep, .reused = false};
    PIPEFLOW_RETURN_IF_ERROR(record_request(db_, request_id, request, now));
  }
  PIPEFLOW_ASSIGN_OR_RETURN(auto created, get(sweep));
  PIPEFLOW_RETURN_IF_ERROR(transaction.commit());
  return created;
}

Result<std::optional<Claim>> JobStore::claim(std::string_view worker_id, std::string_view code_version,
                                             std::chrono::seconds lease_duration, Timestamp now) {
  if (worker_id.empty()) return invalid_argument("worker_id is empty");
  if (code_version.empty()) return invalid_argument("code_version is empty");
  if (lease_duration <= std::chrono::seconds::zero()) return invalid_argument("lease_duration must be positive");
  PIPEFLOW_ASSIGN_OR_RETURN(auto transaction, Transaction::begin_immediate(db_));
  PIPEFLOW_ASSIGN_OR_RETURN(auto oldest, db_.prepare(
      "SELECT id FROM jobs WHERE state = 'queued' AND code_version = :code ORDER BY id LIMIT 1"));
  PIPEFLOW_ASSIGN_OR_RETURN(const bool any_queued, oldest.bind(":code", code_version).step());
  if (!any_queued) return std::optional<Claim>();
  const JobId job{oldest.column<std::int64_t>(0)};

  std::string token = random_token();
  const auto lease = std::chrono::duration_cast<std::chrono::milliseconds>(lease_duration);
  PIPEFLOW_ASSIGN_OR_RETURN(auto insert_attempt, db_.prepare(R"sql(
      INSERT INTO attempts (job_id, token, worker_id, lease_ms, started_at, lease_expires_at)
      VALUES (:job, :token, :worker, :lease, :now, :expires))sql"));
  PIPEFLOW_RETURN_IF_ERROR(insert_attempt.bind(":job", job.value)
                               .bind(":token", token)
                               .bind(":worker", worker_id)
                               .bind(":lease", lease.count())
                               .bind(":now", millis(now))
                               .bind(":expires", millis(now + lease))
                               .run());
  PIPEFLOW_ASSIGN_OR_RETURN(auto start, db_.prepare(R"sql(
      UPDATE jobs SET state = 'running', latest_attempt = :attempt, updated_at = :now WHERE id = :job)sql"));
  PIPEFLOW_RETURN_IF_ERROR(
      start.bind(":attempt", db_.last_insert_rowid()).bind(":now", millis(now)).bind(":job", job.value).run());
  PIPEFLOW_ASSIGN_OR_RETURN(auto claimed, get(job));
  PIPEFLOW_RETURN_IF_ERROR(transaction.commit());
  return std::optional(Claim{std::move(claimed), std::move(token)});
}

Result<HeartbeatReply> JobStore::heartbeat(JobId job, std::string_view token, Timestamp now) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto transaction, Transaction::begin_immediate(db_));
  PIPEFLOW_ASSIGN_OR_RETURN(const Attempt attempt, find_attempt(db_, job, token));
  if (attempt.outcome == "cancelled") return HeartbeatReply{true, attempt.lease_expires_at};
  if (attempt.outcome) return refuse_ended(job, *attempt.outcome);

  const Timestamp expires = now + attempt.lease;
  PIPEFLOW_ASSIGN_OR_RETURN(auto renew,
                            db_.prepare("UPDATE attempts SET lease_expires_at = :expires WHERE id = :attempt"));
  PIPEFLOW_RETURN_IF_ERROR(renew.bind(":expires", millis(expires)).bind(":attempt", attempt.id).run());
  PIPEFLOW_RETURN_IF_ERROR(transaction.commit());
  return HeartbeatReply{false, expires};
}

Result<LostWorkers> JobStore::requeue_expired(Timestamp now) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto transaction, Transaction::begin_immediate(db_));
  // The job fails instead once its workers are lost max_lost_workers times: a scene that kills whatever
  // runs it would otherwise be requeued for ever.
  PIPEFLOW_ASSIGN_OR_RETURN(auto requeue, db_.prepare(R"sql(
      UPDATE jobs SET lost_workers = lost_workers + 1, updated_at = :now,
                      state = CASE WHEN lost_workers + 1 >= :max_lost THEN 'failed' ELSE 'queued' END,
                      failure_reason = CASE WHEN lost_workers + 1 >= :max_lost THEN :reason END
      WHERE state = 'running' AND latest_attempt IN
            (SELECT id FROM attempts WHERE outcome IS NULL AND lease_expires_at <= :now)
      RETURNING id, state)sql"));
  requeue.bind(":now", millis(now)).bind(":max_lost", options_.max_lost_workers).bind(":reason", options_.lost_workers_failure);
  LostWorkers lost;
  for (;;) {
    PIPEFLOW_ASSIGN_OR_RETURN(const bool has_row, requeue.step());
    if (!has_row) break;
    (requeue.column<std::string>(1) == "queued" ? lost.requeued : lost.failed)
        .push_back(JobId{requeue.column<std::int64_t>(0)});
  }
  PIPEFLOW_ASSIGN_OR_RETURN(auto lose, db_.prepare(R"sql(
      UPDATE attempts SET outcome = 'lost', ended_at = :now WHERE outcome IS NULL AND lease_expires_at <= :now)sql"));
  PIPEFLOW_RETURN_IF_ERROR(lose.bind(":now", millis(now)).run());
  PIPEFLOW_RETURN_IF_ERROR(transaction.commit());
  std::sort(lost.requeued.begin(), lost.requeued.end());
  std::sort(lost.failed.begin(), lost.failed.end());
  return lost;
}

Status JobStore::renew_running_leases(Timestamp now) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto renew, db_.prepare(
      "UPDATE attempts SET lease_expires_at = :now + lease_ms WHERE outcome IS NULL"));
  return renew.bind(":now", millis(now)).run();
}

Result<bool> JobStore::attempt_committed(JobId job, std::string_view token) {
  PIPEFLOW_ASSIGN_OR_RETURN(const Attempt attempt, find_attempt(db_, job, token));
  if (attempt.outcome == "succeeded") return true;
  if (attempt.outcome) return refuse_ended(job, *attempt.outcome);
  return false;
}

Result<Job> JobStore::fail(JobId job, std::string_view token, std::string_view reason, Failure failure, Timestamp now,
                           std::string_view result_path) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto transaction, Transaction::begin_immediate(db_));
  PIPEFLOW_ASSIGN_OR_RETURN(const Attempt attempt, find_attempt(db_, job, token));
  if (attempt.outcome == "failed") return get(job);  // a repeated call
  if (attempt.outcome) return refuse_ended(job, *attempt.outcome);

  PIPEFLOW_ASSIGN_OR_RETURN(const Job before, get(job));
  const int failed_attempts = before.failed_attempts + 1;
  const bool final = failure == Failure::permanent || failed_attempts >= options_.max_attempts;
  PIPEFLOW_RETURN_IF_ERROR(end_attempt(db_, attempt.id, "failed", reason, now));
  PIPEFLOW_ASSIGN_OR_RETURN(auto update, db_.prepare(R"sql(
      UPDATE jobs SET state = :state, failed_attempts = :failed_attempts, failure_reason = :reason,
                      result_path = :path, updated_at = :now
      WHERE id = :job)sql"));
  const bool has_result = final && !result_path.empty();
  PIPEFLOW_RETURN_IF_ERROR(update.bind(":state", to_string(final ? JobState::failed : JobState::queued))
                               .bind(":failed_attempts", failed_attempts)
                               .bind(":reason", final ? std::optional(reason) : std::nullopt)
                               .bind(":path", has_result ? std::optional(result_path) : std::nullopt)
                               .bind(":now", millis(now))
                               .bind(":job", job.value)
                               .run());
  PIPEFLOW_ASSIGN_OR_RETURN(auto failed, get(job));
  PIPEFLOW_RETURN_IF_ERROR(transaction.commit());
  return failed;
}

Result<Job> JobStore::complete(JobId job, std::string_view token, std::string_view result_path,
                               std::string_view summary_json, Timestamp now) {
  if (result_path.empty()) return invalid_argument("result_path is empty");
  PIPEFLOW_ASSIGN_OR_RETURN(auto transaction, Transaction::begin_immediate(db_));
  PIPEFLOW_ASSIGN_OR_RETURN(const Attempt attempt, find_attempt(db_, job, token));
  if (attempt.outcome == "succeeded") return get(job);  // a replayed upload: the result stays as stored
  if (attempt.outcome) return refuse_ended(job, *attempt.outcome);

  PIPEFLOW_RETURN_IF_ERROR(end_attempt(db_, attempt.id, "succeeded", std::nullopt, now));
  PIPEFLOW_ASSIGN_OR_RETURN(auto update, db_.prepare(R"sql(
      UPDATE jobs SET state = 'succeeded', result_path = :path, summary_json = :summary, updated_at = :now
      WHERE id = :job)sql"));
  PIPEFLOW_RETURN_IF_ERROR(update.bind(":path", result_path)
                               .bind(":summary", summary_json)
                               .bind(":now", millis(now))
                               .bind(":job", job.value)
                               .run());
  PIPEFLOW_ASSIGN_OR_RETURN(auto completed, get(job));
  PIPEFLOW_RETURN_IF_ERROR(transaction.commit());
  return completed;
}

Result<Job> JobStore::cancel(JobId job, Timestamp now) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto transaction, Transaction::begin_immediate(db_));
  PIPEFLOW_ASSIGN_OR_RETURN(const int cancelled, cancel_selected(db_, job, std::nullopt, now));
  PIPEFLOW_ASSIGN_OR_RETURN(auto after, get(job));
  if (cancelled == 0) {
    return failed_precondition(job_name(job) + " is " + std::string(to_string(after.state)) +
                               ": only a queued or running job can be cancelled");
  }
  PIPEFLOW_RETURN_IF_ERROR(transaction.commit());
  return after;
}

Result<Sweep> JobStore::cancel(SweepId sweep, Timestamp now) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto transaction, Transaction::begin_immediate(db_));
  PIPEFLOW_ASSIGN_OR_RETURN(const int cancelled, cancel_selected(db_, std::nullopt, sweep, now));
  PIPEFLOW_ASSIGN_OR_RETURN(auto after, get(sweep));
  if (cancelled == 0) return failed_precondition(sweep_name(sweep) + " has no queued or running job to cancel");
  PIPEFLOW_RETURN_IF_ERROR(transaction.commit());
  return after;
}

Result<Job> JobStore::retry(JobId job, Timestamp now) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto transaction, Transaction::begin_immediate(db_));
  PIPEFLOW_ASSIGN_OR_RETURN(const int retried, retry_selected(db_, job, std::nullopt, now));
  PIPEFLOW_ASSIGN_OR_RETURN(auto after, get(job));
  if (retried == 0) {
    return failed_precondition(job_name(job) + " is " + std::string(to_string(after.state)) +
                               ": only a failed or cancelled job can be retried");
  }
  PIPEFLOW_RETURN_IF_ERROR(transaction.commit());
  return after;
}

Result<Sweep> JobStore::retry(SweepId sweep, Timestamp now) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto transaction, Transaction::begin_immediate(db_));
  PIPEFLOW_ASSIGN_OR_RETURN(const int retried, retry_selected(db_, std::nullopt, sweep, now));
  PIPEFLOW_ASSIGN_OR_RETURN(auto after, get(sweep));
  if (retried == 0) return failed_precondition(sweep_name(sweep) + " has no failed or cancelled job to retry");
  PIPEFLOW_RETURN_IF_ERROR(transaction.commit());
  return after;
}

Result<Job> JobStore::release(JobId job, std::string_view token, std::string_view reason, Timestamp now) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto transaction, Transaction::begin_immediate(db_));
  PIPEFLOW_ASSIGN_OR_RETURN(const Attempt attempt, find_attempt(db_, job, token));
  if (attempt.outcome == "released" || attempt.outcome == "cancelled") return get(job);  // repeated, or too late
  if (attempt.outcome) return refuse_ended(job, *attempt.outcome);
  PIPEFLOW_RETURN_IF_ERROR(end_attempt(db_, attempt.id, "released", reason, now));
  PIPEFLOW_ASSIGN_OR_RETURN(auto requeue, db_.prepare(R"sql(
      UPDATE jobs SET state = 'queued', releases = releases + 1, updated_at = :now WHERE id = :job)sql"));
  PIPEFLOW_RETURN_IF_ERROR(requeue.bind(":now", millis(now)).bind(":job", job.value).run());
  PIPEFLOW_ASSIGN_OR_RETURN(auto released, get(job));
  PIPEFLOW_RETURN_IF_ERROR(transaction.commit());
  return released;
}

Result<std::optional<std::string>> JobStore::record_checkpoint(JobId job, std::string_view token, std::string_view path,
                                                               std::int64_t step, double time, Timestamp now) {
  if (path.empty()) return invalid_argument("the checkpoint path is empty");
  PIPEFLOW_ASSIGN_OR_RETURN(auto transaction, Transaction::begin_immediate(db_));
  PIPEFLOW_ASSIGN_OR_RETURN(const Attempt attempt, find_attempt(db_, job, token));
  if (attempt.outcome) return refuse_ended(job, *attempt.outcome);
  PIPEFLOW_ASSIGN_OR_RETURN(const Job before, get(job));
  if (before.checkpoint_step && *before.checkpoint_step >= step) {
    return failed_precondition(job_name(job) + " holds a checkpoint of step " + std::to_string(*before.checkpoint_step) +
                               ", not older than this one of step " + std::to_string(step));
  }
  PIPEFLOW_ASSIGN_OR_RETURN(auto update, db_.prepare(R"sql(
      UPDATE jobs SET checkpoint_path = :path, checkpoint_step = :step, checkpoint_time = :time, updated_at = :now
      WHERE id = :job)sql"));
  PIPEFLOW_RETURN_IF_ERROR(update.bind(":path", path)
                               .bind(":step", step)
                               .bind(":time", time)
                               .bind(":now", millis(now))
                               .bind(":job", job.value)
                               .run());
  PIPEFLOW_RETURN_IF_ERROR(transaction.commit());
  return before.checkpoint_path;
}

Result<std::vector<std::string>> JobStore::take_finished_checkpoints() {
  PIPEFLOW_ASSIGN_OR_RETURN(auto transaction, Transaction::begin_immediate(db_));
  PIPEFLOW_ASSIGN_OR_RETURN(auto finished, db_.prepare(R"sql(
      SELECT checkpoint_path FROM jobs
      WHERE checkpoint_path IS NOT NULL AND state IN ('succeeded', 'failed', 'cancelled'))sql"));
  std::vector<std::string> paths;
  for (;;) {
    PIPEFLOW_ASSIGN_OR_RETURN(const bool has_row, finished.step());
    if (!has_row) break;
    paths.push_back(finished.column<std::string>(0));
  }
  if (paths.empty()) return paths;
  finished.reset();
  PIPEFLOW_RETURN_IF_ERROR(db_.execute(R"sql(
      UPDATE jobs SET checkpoint_path = NULL, checkpoint_step = NULL, checkpoint_time = NULL
      WHERE checkpoint_path IS NOT NULL AND state IN ('succeeded', 'failed', 'cancelled'))sql"));
  PIPEFLOW_RETURN_IF_ERROR(transaction.commit());
  return paths;
}

Result<std::vector<std::string>> JobStore::checkpoint_paths() {
  return column_values(db_, "SELECT checkpoint_path FROM jobs WHERE checkpoint_path IS NOT NULL");
}

Result<std::vector<std::string>> JobStore::result_paths() {
  return column_values(db_, "SELECT DISTINCT result_path FROM jobs WHERE result_path IS NOT NULL");
}

Result<Job> JobStore::get(JobId job) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto query, db_.prepare(std::string(kSelectJob) + "WHERE j.id = :job"));
  PIPEFLOW_ASSIGN_OR_RETURN(const bool found, query.bind(":job", job.value).step());
  if (!found) return Status(StatusCode::not_found, "no " + job_name(job));
  return read_job(query);
}

Result<Sweep> JobStore::get(SweepId sweep) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto query, db_.prepare(kSelectSweep + " WHERE s.id = :sweep"));
  PIPEFLOW_ASSIGN_OR_RETURN(const bool found, query.bind(":sweep", sweep.value).step());
  if (!found) return Status(StatusCode::not_found, "no " + sweep_name(sweep));
  std::vector<Sweep> one{read_sweep(query)};
  PIPEFLOW_RETURN_IF_ERROR(add_job_counts(db_, one));
  return std::move(one.front());
}

Result<std::vector<Job>> JobStore::list(const JobFilter& filter) {
  if (filter.limit < 0 || filter.offset < 0) return invalid_argument("limit and offset must not be negative");
  PIPEFLOW_ASSIGN_OR_RETURN(auto query, db_.prepare(std::string(kSelectJob) + R"sql(
      WHERE (:sweep IS NULL OR j.sweep_id = :sweep) AND (:state IS NULL OR j.state = :state)
            AND (:name IS NULL OR j.name = :name))sql" + label_filter(filter.labels, "job_labels", "job_id", "j.id") +
                                                     " ORDER BY j.id LIMIT :limit OFFSET :offset"));
  query.bind(":sweep", id_or_null(filter.sweep))
      .bind(":state", filter.state ? std::optional(to_string(*filter.state)) : std::nullopt)
      .bind(":name", filter.name)
      .bind(":limit", filter.limit)
      .bind(":offset", filter.offset);
  bind_label_filter(query, filter.labels);
  std::vector<Job> jobs;
  for (;;) {
    PIPEFLOW_ASSIGN_OR_RETURN(const bool has_row, query.step());
    if (!has_row) return jobs;
    PIPEFLOW_ASSIGN_OR_RETURN(auto job, read_job(query));
    jobs.push_back(std::move(job));
  }
}

Result<std::vector<Sweep>> JobStore::list_sweeps(const SweepFilter& filter) {
  if (filter.limit < 0 || filter.offset < 0) return invalid_argument("limit and offset must not be negative");
  PIPEFLOW_ASSIGN_OR_RETURN(auto query,
                            db_.prepare(kSelectSweep + " WHERE (:name IS NULL OR s.name = :name)" +
                                        label_filter(filter.labels, "sweep_labels", "sweep_id", "s.id") +
                                        " ORDER BY s.id LIMIT :limit OFFSET :offset"));
  query.bind(":name", filter.name).bind(":limit", filter.limit).bind(":offset", filter.offset);
  bind_label_filter(query, filter.labels);
  std::vector<Sweep> sweeps;
  for (;;) {
    PIPEFLOW_ASSIGN_OR_RETURN(const bool has_row, query.step());
    if (!has_row) break;
    sweeps.push_back(read_sweep(query));
  }
  PIPEFLOW_RETURN_IF_ERROR(add_job_counts(db_, sweeps));
  return sweeps;
}

Result<Erased> JobStore::erase(JobId job, bool force, Timestamp now) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto transaction, Transaction::begin_immediate(db_));
  PIPEFLOW_ASSIGN_OR_RETURN(const Job found, get(job));
  if (found.sweep) {
    return failed_precondition(job_name(job) + " is point " + std::to_string(found.sweep_point) + " of " +
                               sweep_name(*found.sweep) + ": it goes only with its sweep");
  }
  PIPEFLOW_ASSIGN_OR_RETURN(auto erased, erase_selected(db_, job, std::nullopt, force, now));
  PIPEFLOW_RETURN_IF_ERROR(transaction.commit());
  return erased;
}

Result<Erased> JobStore::erase(SweepId sweep, bool force, Timestamp now) {
  PIPEFLOW_ASSIGN_OR_RETURN(auto transaction, Transaction::begin_immediate(db_));
  PIPEFLOW_RETURN_IF_ERROR(get(sweep));
  PIPEFLOW_ASSIGN_OR_RETURN(auto erased, erase_selected(db_, std::nullopt, sweep, force, now));
  for (const char* sql : {"DELETE FROM sweep_labels WHERE sweep_id = :sweep",
                          "DELETE FROM submit_requests WHERE sweep_id = :sweep",
                          "DELETE FROM sweeps WHERE id = :sweep"}) {
    PIPEFLOW_ASSIGN_OR_RETURN(auto remove, db_.prepare(sql));
    PIPEFLOW_RETURN_IF_ERROR(remove.bind(":sweep", sweep.value).run());
  }
  PIPEFLOW_RETURN_IF_ERROR(transaction.commit());
  return erased;
}

Result<std::vector<CodeBacklog>> JobStore::backlog_by_code() {
  PIPEFLOW_ASSIGN_OR_RETURN(auto query, db_.prepare(R"sql(
      SELECT code_version, count(*) FILTER (WHERE state = 'queued'), count(*) FILTER (WHERE state = 'running')
      FROM jobs WHERE state IN ('queued', 'running') GROUP BY code_version ORDER BY code_version)sql"));
  std::vector<CodeBacklog> backlog;
  for (;;) {
    PIPEFLOW_ASSIGN_OR_RETURN(const bool has_row, query.step());
    if (!has_row) return backlog;
    backlog.push_back({query.column<std::string>(0), query.column<std::int64_t>(1), query.column<std::int64_t>(2)});
  }
}

}  // namespace pipeflow::server
