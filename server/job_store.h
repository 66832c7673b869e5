#pragma once
// The service's job queue in one SQLite file: sweeps, jobs and the attempts to run them.
//
// States: queued -> running -> succeeded | failed | cancelled. A claim starts an attempt with a fresh
// random token and a lease; the worker renews the lease by heartbeat and ends the attempt with
// complete() or fail(), each checked against the token, or hands the job back with release(). A lease
// that lapses (a lost worker) or a release puts the job back in the queue without counting against its
// retry limit (lost workers have a limit of their own); the next attempt resumes from the job's newest
// checkpoint. Results are committed exactly
// once.
//
// Thread safety: a JobStore is one connection and is not thread-safe. The server owns one and calls
// it from one thread at a time (SQLite takes one writer at a time in any case); every write is one
// BEGIN IMMEDIATE transaction, so a crash leaves each operation done or not done.
//
// Time is passed in (`now`) so that tests control it; it is stored in milliseconds since the epoch.
#include <array>
#include <chrono>
#include <compare>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sqlite.h"
#include "status.h"

namespace pipeflow::server {

using Timestamp = std::chrono::sys_time<std::chrono::milliseconds>;

enum class JobState { queued, running, succeeded, failed, cancelled };
inline constexpr int kJobStateCount = 5;
std::string_view to_string(JobState state);
// succeeded, failed or cancelled: nothing more happens to the job unless it is retried.
bool is_finished(JobState state);

struct JobId {
  std::int64_t value = 0;
  friend auto operator<=>(const JobId&, const JobId&) = default;
};
struct SweepId {
  std::int64_t value = 0;
  friend auto operator<=>(const SweepId&, const SweepId&) = default;
};

// Ids as users see them: "j42", "s7" (the letter tells a job from a sweep where either is taken).
std::string to_string(JobId job);
std::string to_string(SweepId sweep);
// The id written as to_string writes it; empty for anything else.
std::optional<JobId> parse_job_id(std::string_view text);
std::optional<SweepId> parse_sweep_id(std::string_view text);

// Labels, key and value, ordered by key with each key once. Keys and values hold no control characters
// (the store keeps them apart by two).
using Labels = std::vector<std::pair<std::string, std::string>>;

// What a client calls a job or a sweep: a name (a sweep's is unique among the sweeps) and labels.
struct Naming {
  std::optional<std::string> name{};
  Labels labels{};
};

// A scene to run: as submitted and as resolved at submission (what a worker runs), the code identity it
// is submitted under, and the canonical hash of the resolved scene and that identity, which identifies
// runs that would give the same result.
struct SceneToRun {
  std::string text{};
  std::string resolved_text{};
  std::string code_version{};  // only a worker of this code identity runs the job
  std::uint64_t hash = 0;
  std::int64_t sweep_point = 0;  // its point in a sweep (create_sweep)
  std::string point_values{};    // that point's axis values, serialized by the caller (bytes)
};

struct Job {
  JobId id;
  std::optional<SweepId> sweep;
  std::int64_t sweep_point = 0;
  std::string point_values;  // as the caller serialized them (SceneToRun::point_values)
  JobState state = JobState::queued;
  std::string scene_text;
  std::string resolved_text{};
  std::string code_version{};  // SceneToRun::code_version
  std::uint64_t scene_hash = 0;
  int failed_attempts = 0;                    // attempts that failed; lost workers are counted apart
  std::optional<std::string> failure_reason;  // state failed: why
  std::optional<std::string> result_path;     // state succeeded: the committed result file ...
  std::optional<std::string> summary_json;    // ... and its summary
  std::optional<JobId> result_of;             // a sweep job reusing the stored result of that job
  std::optional<std::string> worker_id;       // of the latest attempt
  std::optional<Timestamp> lease_expires_at;  // state running: when the worker is presumed lost
  std::optional<Timestamp> started_at;        // of the latest attempt
  // The newest checkpoint of its attempts (a path under the data directory), until the job finishes.
  std::optional<std::string> checkpoint_path;
  std::optional<std::int64_t> checkpoint_step;
  double checkpoint_time = 0;  // s of simulated time
  int releases = 0;            // attempts handed back by their workers (release())
  int lost_workers = 0;        // attempts whose lease lapsed (requeue_expired())
  std::optional<std::string> name;
  Labels labels;               // its own, or its sweep's
  Timestamp created_at;
  Timestamp updated_at;
};

struct Sweep {
  SweepId id;
  std::string spec_text;  // the sweep file as submitted
  Timestamp created_at;
  std::optional<std::string> name;
  Labels labels;
  std::array<std::int64_t, kJobStateCount> job_counts{};  // indexed by JobState

  std::int64_t jobs_in(JobState state) const { return job_counts[static_cast<int>(state)]; }
  std::int64_t job_count() const;
};

struct Submitted {
  Job job;
  bool reused = false;  // an identical scene had already succeeded: this is that job
};

struct Claim {
  Job job;            // running, with its lease
  std::string token;  // proves the attempt in heartbeat(), complete() and fail()
};

// What requeue_expired() did with the jobs of lost workers.
struct LostWorkers {
  std::vector<JobId> requeued;
  std::vector<JobId> failed;  // lost Options::max_lost_workers times
};

struct HeartbeatReply {
  bool cancelled = false;      // the job was cancelled: stop running it
  Timestamp lease_expires_at;  // the renewed lease (unchanged when cancelled)
};

// Whether another attempt may succeed where this one failed.
enum class Failure {
  retryable,  // e.g. the worker ran out of disk: queued again until the retry limit
  permanent,  // the job's own fault (a bad scene, numerical instability): failed at once
};

// The unfinished jobs of one code identity: what workers of that code have left to do.
struct CodeBacklog {
  std::string code_version;
  std::int64_t queued = 0;
  std::int64_t running = 0;
};

struct JobFilter {
  std::optional<SweepId> sweep = std::nullopt;   // empty: jobs of any sweep or of none
  std::optional<JobState> state = std::nullopt;  // all states
  std::optional<std::string> name = std::nullopt;  // only jobs of this name; empty: any
  Labels labels = {};                              // only jobs with every one of these
  std::int64_t limit = 100;
  std::int64_t offset = 0;
};

struct SweepFilter {
  std::optional<std::string> name = std::nullopt;  // as JobFilter's, of sweeps
  Labels labels = {};
  std::int64_t limit = 100;
  std::int64_t offset = 0;
};

// What erase() removed: the jobs, and the files that no job names any more (paths under the data
// directory), which the caller removes once erase() has returned.
struct Erased {
  std::vector<JobId> jobs;
  std::vector<std::string> files;
};

class JobStore {
 public:
  inline static constexpr int kSchemaVersion = 5;
  // The code version of every job that schema versions 1 and 2 stored (they kept none): all were
  // submitted under pipeflow 0.1.0, the release before code identities, whose version their hash covers.
  inline static constexpr std::string_view kLegacyCodeVersion = "0.1.0";

  // A job as schema version 1 stored it: the scene as submitted, the axis values as "path=value" lines.
  struct Version1Job {
    std::string scene_text;
    std::string point_values_text;
  };
  // What version 2 keeps of it beyond version 1 (resolved_text, hash and point_values; text and
  // code_version are unused: the job is of kLegacyCodeVersion).
  using Upgrade = std::function<Result<SceneToRun>(const Version1Job&)>;

  struct Options {
    sqlite::Synchronous synchronous = sqlite::Synchronous::full;
    std::chrono::milliseconds busy_timeout{5000};
    int max_attempts = 3;  // failed attempts after which a retryable failure fails the job
    // Lost workers (lapsed leases) after which the job fails with lost_workers_failure as its reason
    // instead of being requeued: a job that kills whatever runs it.
    int max_lost_workers = 10;
    std::string lost_workers_failure = "its workers stopped heartbeating";
    // Turns a version-1 job into version 2's columns, which need the scene code and the contract that
    // the store does not link. Without it a version-1 database is refused.
    Upgrade upgrade_version1{};
  };

  // Opens the database, creating the schema in an empty one and upgrading one of schema version 1 to 4
  // in one transaction (1 to 2 to 3 to 4 to 5). A database of another schema version, or one that is not a
  // pipeflow database, is refused (FAILED_PRECONDITION).
  static Result<JobStore> open(const std::filesystem::path& path, const Options& options);

  // Queues a scene, alone or into an existing sweep. Unless force, a scene whose hash has already
  // succeeded is not queued again: that job is returned, with reused set. A request_id (the client's,
  // the same for its retries) seen within the last 24 hours returns what its first submission returned.
  // A new job gets `naming`; a reused one keeps its own.
  Result<Submitted> submit(const SceneToRun& scene, std::optional<SweepId> sweep, bool force, Timestamp now,
                           std::string_view request_id = {}, const Naming& naming = {});
  // Creates a sweep with one job per scene, in one transaction. Unless force, a scene whose hash
  // has already succeeded becomes a job that is succeeded from the start, with that job's result
  // (result_of), so that the sweep still lists every point.
  // A request_id seen before returns that sweep, as for submit(). The sweep gets `naming`, and each of
  // its jobs the labels; FAILED_PRECONDITION when another sweep has the name.
  Result<Sweep> create_sweep(std::string_view spec_text, std::span<const SceneToRun> scenes, bool force, Timestamp now,
                             std::string_view request_id = {}, const Naming& naming = {});

  // The oldest queued job (by submission) of code_version, the worker's code identity, now running for
  // worker_id under a lease of lease_duration; empty when no job of that code is queued. Jobs of lost
  // workers return to the queue only through requeue_expired(), which the server calls periodically.
  Result<std::optional<Claim>> claim(std::string_view worker_id, std::string_view code_version,
                                     std::chrono::seconds lease_duration, Timestamp now);
  // Renews the lease by the claim's duration from now, also when it has lapsed but the job was not
  // requeued yet (the worker is alive after all). ABORTED for a stale token; for a cancelled job no
  // error but cancelled set.
  Result<HeartbeatReply> heartbeat(JobId job, std::string_view token, Timestamp now);
  // Queues again every running job whose lease ended at or before now, or fails it when that was its
  // max_lost_workers-th lost worker; returns them.
  Result<LostWorkers> requeue_expired(Timestamp now);
  // Every running attempt's lease runs a full lease from now: a server that starts cannot tell how
  // long its workers could not reach it.
  Status renew_running_leases(Timestamp now);
  // Ends the attempt as failed: the job is queued again if the failure is retryable and the retry
  // limit not reached, else failed with reason (and result_path, a partial result, when not empty).
  // Repeating the call is a no-op. ABORTED for a stale token, FAILED_PRECONDITION for a cancelled job
  // (as for complete()).
  Result<Job> fail(JobId job, std::string_view token, std::string_view reason, Failure failure, Timestamp now,
                   std::string_view result_path = {});
  // Whether an upload with this token may go on: false while the attempt runs, true when it already
  // committed its result (a replay, which stores nothing). Refused as heartbeat() refuses: ABORTED for a
  // stale token or an attempt ended otherwise, FAILED_PRECONDITION for a cancelled job, NOT_FOUND.
  Result<bool> attempt_committed(JobId job, std::string_view token);
  // Commits the result, once: repeating the call with the same token returns the stored job unchanged.
  Result<Job> complete(JobId job, std::string_view token, std::string_view result_path, std::string_view summary_json,
                       Timestamp now);

  // Hands a running attempt's job back to the queue at once (its worker is stopping): the attempt ends as
  // released, which neither counts against the retry limit nor waits for the lease; the job's checkpoint
  // stays for the next attempt. Repeating the call, or a job cancelled meanwhile, changes nothing.
  // ABORTED for a stale token.
  Result<Job> release(JobId job, std::string_view token, std::string_view reason, Timestamp now);
  // Makes `path` the job's checkpoint, of `step` at simulated `time`, and returns the path it replaces
  // (the caller removes that file). ABORTED for an attempt that has ended, FAILED_PRECONDITION when the
  // job already holds a checkpoint of this step or a later one.
  Result<std::optional<std::string>> record_checkpoint(JobId job, std::string_view token, std::string_view path,
                                                       std::int64_t step, double time, Timestamp now);
  // The checkpoints of finished jobs, which are cleared from their rows: the caller removes the files.
  Result<std::vector<std::string>> take_finished_checkpoints();
  // Every checkpoint a job holds (the server's start removes the files that no job names).
  Result<std::vector<std::string>> checkpoint_paths();
  // Every result file a job names, once (a reused result is named by several).
  Result<std::vector<std::string>> result_paths();

  // A queued or running job becomes cancelled; its worker learns it at its next heartbeat.
  Result<Job> cancel(JobId job, Timestamp now);
  // Cancels every queued and running job of the sweep; FAILED_PRECONDITION when there is none.
  Result<Sweep> cancel(SweepId sweep, Timestamp now);
  // A failed or cancelled job is queued again with its retry count reset.
  Result<Job> retry(JobId job, Timestamp now);
  // Retries every failed and cancelled job of the sweep; FAILED_PRECONDITION when there is none.
  Result<Sweep> retry(SweepId sweep, Timestamp now);

  // Removes a job that is not part of a sweep, or a sweep with all its jobs, in one transaction:
  // their rows, attempts, labels and remembered request ids. With force its queued and running jobs are
  // cancelled first (their workers' next call finds no job and gives up); without, they are refused
  // (FAILED_PRECONDITION). A job that reused a removed job's result keeps the file, and its result_of no
  // longer names the removed job. The files come back for the caller to remove after the commit: a crash between leaves
  // files that no row names, which the server's start removes, never a row naming a missing file.
  Result<Erased> erase(JobId job, bool force, Timestamp now);
  Result<Erased> erase(SweepId sweep, bool force, Timestamp now);

  Result<Job> get(JobId job);
  Result<Sweep> get(SweepId sweep);
  // At most limit jobs, skipping offset, in submission (id) order.
  Result<std::vector<Job>> list(const JobFilter& filter);
  // At most limit sweeps, skipping offset, in id order, with their job counts.
  Result<std::vector<Sweep>> list_sweeps(const SweepFilter& filter);
  // The queued and running jobs of each code identity that has any, ordered by code_version.
  Result<std::vector<CodeBacklog>> backlog_by_code();

  int max_attempts() const { return options_.max_attempts; }
  int max_lost_workers() const { return options_.max_lost_workers; }

  // PRAGMA integrity_check: ok, or INTERNAL with what it found.
  Status check_integrity() { return db_.check_integrity(); }

 private:
  JobStore(sqlite::Database db, const Options& options) : db_(std::move(db)), options_(options) {}

  sqlite::Database db_;
  Options options_;
};

}  // namespace pipeflow::server
