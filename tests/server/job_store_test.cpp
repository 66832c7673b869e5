// The job queue against real SQLite databases: every transition, every refused one, leases, tokens,
// retries, deduplication, sweeps, durability and the schema version. Every store test runs on each
// configuration of the store (a file with synchronous FULL, one with NORMAL, and in memory).
#include "job_store.h"

#include <gtest/gtest.h>

#include <ostream>
#include <stdexcept>

#include "support/test_support.h"

namespace pipeflow::server {
namespace {

using namespace std::chrono_literals;
using testing::ScratchDir;

constexpr Timestamp kStart{std::chrono::milliseconds(1'800'000'000'000)};
constexpr std::chrono::seconds kLease = 30s;
constexpr const char* kCode = "code-a";  // the code identity jobs are submitted under and workers run

// The value of a result that must succeed; an error fails the test with its message.
template <class T>
T value_of(Result<T> result) {
  if (!result.ok()) throw std::runtime_error("unexpected error: " + result.status().message());
  return std::move(result).value();
}

// Scene n under code `code`, with a resolved text and a hash of its own (1000 + n).
SceneToRun scene(int n, const std::string& code = kCode) {
  return {.text = "seed: " + std::to_string(n) + "\n",
          .resolved_text = "seed: " + std::to_string(n) + " run { timestep: 1e-6 }\n",
          .code_version = code,
          .hash = 1000 + static_cast<std::uint64_t>(n)};
}

void expect_code(const Status& status, StatusCode code) { EXPECT_EQ(status.code(), code) << status.message(); }

// PRAGMA integrity_check on a database file, through a connection of its own.
void expect_intact(const std::filesystem::path& path) {
  if (std::filesystem::exists(path)) {
    expect_code(value_of(sqlite::Database::open(path, {})).check_integrity(), StatusCode::ok);
  }
}

struct StoreConfig {
  std::string name;
  bool in_memory = false;
  sqlite::Synchronous synchronous = sqlite::Synchronous::full;
};
void PrintTo(const StoreConfig& config, std::ostream* out) { *out << config.name; }

class JobStoreTest : public ::testing::TestWithParam<StoreConfig> {
 protected:
  void SetUp() override { store_.emplace(open_store()); }
  void TearDown() override {
    if (store_) expect_code(store_->check_integrity(), StatusCode::ok);
  }

  JobStore open_store() {
    const std::filesystem::path path = GetParam().in_memory ? ":memory:" : scratch_ / "jobs.db";
    return value_of(JobStore::open(path, {.synchronous = GetParam().synchronous, .max_attempts = 3}));
  }

  JobStore& store() { return *store_; }
  JobId submit(int n) { return value_of(store().submit(scene(n), std::nullopt, false, kStart)).job.id; }
  Claim claim(Timestamp now = kStart) {
    auto claimed = value_of(store().claim("worker-a", kCode, kLease, now));
    if (!claimed) throw std::runtime_error("nothing to claim");
    return *claimed;
  }
  Job job(JobId id) { return value_of(store().get(id)); }
  // Submits scene n and runs it to success.
  JobId run_to_success(int n) {
    submit(n);
    const Claim claimed = claim();
    return value_of(store().complete(claimed.job.id, claimed.token, "results/" + std::to_string(n) + ".h5",
                                     R"({"mass_flux": 0.007})", kStart + 1s))
        .id;
  }

  ScratchDir scratch_;
  std::optional<JobStore> store_;
};

TEST_P(JobStoreTest, SubmitQueuesAJob) {
  const Submitted submitted = value_of(store().submit(scene(1), std::nullopt, false, kStart));
  EXPECT_FALSE(submitted.reused);
  const Job stored = job(submitted.job.id);
  EXPECT_EQ(stored.state, JobState::queued);
  EXPECT_EQ(stored.scene_text, "seed: 1\n");
  EXPECT_EQ(stored.resolved_text, "seed: 1 run { timestep: 1e-6 }\n");
  EXPECT_EQ(stored.scene_hash, 1001u);
  EXPECT_EQ(stored.code_version, kCode);
  EXPECT_EQ(stored.failed_attempts, 0);
  EXPECT_FALSE(stored.sweep);
  EXPECT_FALSE(stored.worker_id);
  EXPECT_FALSE(stored.lease_expires_at);
  EXPECT_FALSE(stored.result_path);
  EXPECT_EQ(stored.created_at, kStart);
  EXPECT_EQ(stored.updated_at, kStart);
}

TEST_P(JobStoreTest, ClaimTakesTheOldestQueuedJobWithAFreshTokenAndALease) {
  const JobId first = submit(1);
  const JobId second = submit(2);
  const Claim a = claim(kStart + 5s);
  EXPECT_EQ(a.job.id, first);
  EXPECT_EQ(a.job.state, JobState::running);
  EXPECT_EQ(a.job.worker_id, "worker-a");
  EXPECT_EQ(a.job.lease_expires_at, kStart + 5s + kLease);
  EXPECT_EQ(a.token.size(), 32u);
  EXPECT_EQ(a.token.find_first_not_of("0123456789abcdef"), std::string::npos);

  const Claim b = claim(kStart + 5s);
  EXPECT_EQ(b.job.id, second);
  EXPECT_NE(a.token, b.token);
  EXPECT_FALSE(value_of(store().claim("worker-a", kCode, kLease, kStart + 5s)));
}

TEST_P(JobStoreTest, ClaimTakesOnlyJobsOfTheWorkersCode) {
  const JobId old_first = submit(1);
  const JobId new_job = value_of(store().submit(scene(2, "code-b"), std::nullopt, false, kStart)).job.id;
  const JobId old_second = submit(3);
  EXPECT_FALSE(value_of(store().claim("worker-c", "code-c", kLease, kStart)));
  const auto new_claim = value_of(store().claim("worker-b", "code-b", kLease, kStart));
  ASSERT_TRUE(new_claim);
  EXPECT_EQ(new_claim->job.id, new_job);
  EXPECT_EQ(new_claim->job.code_version, "code-b");
  EXPECT_FALSE(value_of(store().claim("worker-b", "code-b", kLease, kStart)));
  EXPECT_EQ(claim().job.id, old_first);
  EXPECT_EQ(claim().job.id, old_second);
}

TEST_P(JobStoreTest, BacklogCountsTheUnfinishedJobsOfEachCode) {
  EXPECT_TRUE(value_of(store().backlog_by_code()).empty());
  run_to_success(1);
  submit(2);
  submit(3);
  const JobId cancelled = value_of(store().submit(scene(4, "code-c"), std::nullopt, false, kStart)).job.id;
  value_of(store().cancel(cancelled, kStart));
  value_of(store().submit(scene(5, "code-b"), std::nullopt, false, kStart));
  value_of(store().claim("worker-b", "code-b", kLease, kStart));
  value_of(store().submit(scene(6, "code-b"), std::nullopt, false, kStart));
  claim();

  const std::vector<CodeBacklog> backlog = value_of(store().backlog_by_code());
  ASSERT_EQ(backlog.size(), 2u) << "finished jobs (code-c's) are no backlog";
  EXPECT_EQ(backlog[0].code_version, "code-a");
  EXPECT_EQ(backlog[0].queued, 1);
  EXPECT_EQ(backlog[0].running, 1);
  EXPECT_EQ(backlog[1].code_version, "code-b");
  EXPECT_EQ(backlog[1].queued, 1);
  EXPECT_EQ(backlog[1].running, 1);
}

TEST_P(JobStoreTest, CompleteCommitsTheResult) {
  submit(1);
  const Claim claimed = claim();
  const Job done = value_of(store().complete(claimed.job.id, claimed.token, "r.h5", "{}", kStart + 7s));
  EXPECT_EQ(done.state, JobState::succeeded);
  EXPECT_EQ(done.result_path, "r.h5");
  EXPECT_EQ(done.summary_json, "{}");
  EXPECT_FALSE(done.lease_expires_at);
  EXPECT_EQ(done.updated_at, kStart + 7s);
  EXPECT_EQ(job(claimed.job.id).result_path, "r.h5");
}

TEST_P(JobStoreTest, RepeatedCompletionIsANoOpReturningTheStoredResult) {
  submit(1);
  const Claim claimed = claim();
  value_of(store().complete(claimed.job.id, claimed.token, "first.h5", R"({"q": 1})", kStart + 1s));
  const Job replayed =
      value_of(store().complete(claimed.job.id, claimed.token, "second.h5", R"({"q": 2})", kStart + 2s));
  EXPECT_EQ(replayed.state, JobState::succeeded);
  EXPECT_EQ(replayed.result_path, "first.h5");
  EXPECT_EQ(replayed.summary_json, R"({"q": 1})");
  EXPECT_EQ(replayed.updated_at, kStart + 1s);
  EXPECT_EQ(job(claimed.job.id).result_path, "first.h5");
  // Nor does a completed job come back to the queue.
  EXPECT_FALSE(value_of(store().claim("worker-b", kCode, kLease, kStart + 1h)));
  EXPECT_TRUE(value_of(store().requeue_expired(kStart + 1h)).requeued.empty());
}

TEST_P(JobStoreTest, StaleTokensAreRefused) {
  const JobId id = submit(1);
  const Claim lost = claim(kStart);
  EXPECT_EQ(value_of(store().requeue_expired(kStart + kLease)).requeued, std::vector{id});
  const Claim current = claim(kStart + kLease + 1s);
  EXPECT_EQ(current.job.id, id);

  expect_code(store().heartbeat(id, lost.token, kStart + kLease + 2s).status(), StatusCode::aborted);
  expect_code(store().complete(id, lost.token, "late.h5", "{}", kStart + kLease + 2s).status(), StatusCode::aborted);
  expect_code(store().fail(id, lost.token, "late", Failure::retryable, kStart + kLease + 2s).status(),
              StatusCode::aborted);
  expect_code(store().heartbeat(id, "not-a-token", kStart).status(), StatusCode::aborted);
  expect_code(store().heartbeat(JobId{id.value + 100}, current.token, kStart).status(), StatusCode::not_found);

  // The refusals changed nothing: the current attempt completes.
  EXPECT_EQ(job(id).state, JobState::running);
  EXPECT_EQ(value_of(store().complete(id, current.token, "r.h5", "{}", kStart + kLease + 3s)).result_path, "r.h5");
}

TEST_P(JobStoreTest, TokenOfOneJobIsRefusedForAnother) {
  const JobId first = submit(1);
  const JobId second = submit(2);
  const Claim a = claim();
  ASSERT_EQ(a.job.id, first);
  claim();
  expect_code(store().complete(second, a.token, "r.h5", "{}", kStart).status(), StatusCode::aborted);
  EXPECT_EQ(job(second).state, JobState::running);
}

TEST_P(JobStoreTest, HeartbeatRenewsTheLease) {
  const JobId id = submit(1);
  const Claim claimed = claim(kStart);
  const HeartbeatReply reply = value_of(store().heartbeat(id, claimed.token, kStart + 20s));
  EXPECT_FALSE(reply.cancelled);
  EXPECT_EQ(reply.lease_expires_at, kStart + 20s + kLease);
  EXPECT_EQ(job(id).lease_expires_at, kStart + 20s + kLease);

  EXPECT_TRUE(value_of(store().requeue_expired(kStart + kLease + 1s)).requeued.empty());
  EXPECT_EQ(job(id).state, JobState::running);
  EXPECT_EQ(value_of(store().requeue_expired(kStart + 20s + kLease)).requeued, std::vector{id});
  EXPECT_EQ(job(id).state, JobState::queued);
}

TEST_P(JobStoreTest, ExpiredLeasesRequeueWithoutCountingAgainstTheRetryLimit) {
  const JobId id = submit(1);
  Timestamp now = kStart;
  for (int lost_workers = 0; lost_workers < 5; ++lost_workers) {  // more than max_attempts
    claim(now);
    now += kLease;
    EXPECT_EQ(value_of(store().requeue_expired(now)).requeued, std::vector{id});
    EXPECT_EQ(job(id).state, JobState::queued);
    EXPECT_EQ(job(id).failed_attempts, 0);
    EXPECT_FALSE(job(id).lease_expires_at);
  }
  const Claim last = claim(now);
  EXPECT_EQ(value_of(store().complete(id, last.token, "r.h5", "{}", now)).state, JobState::succeeded);
}

TEST_P(JobStoreTest, RetryableFailuresRequeueUntilTheRetryLimit) {
  const JobId id = submit(1);
  for (int failures = 1; failures <= 2; ++failures) {
    const Claim claimed = claim();
    const Job after = value_of(store().fail(id, claimed.token, "disk full", Failure::retryable, kStart));
    EXPECT_EQ(after.state, JobState::queued);
    EXPECT_EQ(after.failed_attempts, failures);
    EXPECT_FALSE(after.failure_reason);
  }
  const Claim third = claim();
  const Job failed = value_of(store().fail(id, third.token, "disk full", Failure::retryable, kStart));
  EXPECT_EQ(failed.state, JobState::failed);
  EXPECT_EQ(failed.failed_attempts, 3);
  EXPECT_EQ(failed.failure_reason, "disk full");
  EXPECT_FALSE(value_of(store().claim("worker-a", kCode, kLease, kStart)));
}

TEST_P(JobStoreTest, AFailureOfTheJobsOwnFailsAtOnce) {
  const JobId id = submit(1);
  const Claim claimed = claim();
  const Job failed = value_of(store().fail(id, claimed.token, "unstable at t = 0.1 s", Failure::permanent, kStart));
  EXPECT_EQ(failed.state, JobState::failed);
  EXPECT_EQ(failed.failed_attempts, 1);
  EXPECT_EQ(failed.failure_reason, "unstable at t = 0.1 s");
}

TEST_P(JobStoreTest, RepeatedFailIsANoOp) {
  const JobId id = submit(1);
  const Claim claimed = claim();
  value_of(store().fail(id, claimed.token, "disk full", Failure::retryable, kStart));
  const Job again = value_of(store().fail(id, claimed.token, "disk full", Failure::retryable, kStart + 1s));
  EXPECT_EQ(again.state, JobState::queued);
  EXPECT_EQ(again.failed_attempts, 1);
}

TEST_P(JobStoreTest, AReleasedJobIsQueuedAtOnceWithoutCountingAndKeepsItsCheckpoint) {
  const JobId id = submit(1);
  const Claim first = claim();
  EXPECT_FALSE(value_of(store().record_checkpoint(id, first.token, "checkpoints/a.h5", 500, 0.25, kStart + 1s)))
      << "there was no checkpoint to replace";
  const Job released = value_of(store().release(id, first.token, "SIGTERM", kStart + 2s));
  EXPECT_EQ(released.state, JobState::queued);
  EXPECT_EQ(released.releases, 1);
  EXPECT_EQ(released.failed_attempts, 0);
  EXPECT_EQ(released.checkpoint_path, "checkpoints/a.h5");
  EXPECT_EQ(released.checkpoint_step, 500);
  EXPECT_DOUBLE_EQ(released.checkpoint_time, 0.25);
  // Repeated: nothing more changes; the attempt is over for heartbeats and results.
  EXPECT_EQ(value_of(store().release(id, first.token, "SIGTERM", kStart + 3s)).releases, 1);
  expect_code(store().heartbeat(id, first.token, kStart + 3s).status(), StatusCode::aborted);
  expect_code(store().complete(id, first.token, "results/1.h5", "{}", kStart + 3s).status(), StatusCode::aborted);

  // The next attempt gets the job with its checkpoint, and replaces it with newer ones only.
  const Claim second = claim(kStart + 4s);
  EXPECT_EQ(second.job.id, id);
  EXPECT_EQ(second.job.checkpoint_step, 500);
  expect_code(store().record_checkpoint(id, first.token, "checkpoints/stale.h5", 900, 0.4, kStart + 5s).status(),
              StatusCode::aborted);
  expect_code(store().record_checkpoint(id, second.token, "checkpoints/old.h5", 500, 0.25, kStart + 5s).status(),
              StatusCode::failed_precondition);
  EXPECT_EQ(value_of(store().record_checkpoint(id, second.token, "checkpoints/b.h5", 800, 0.4, kStart + 5s)),
            "checkpoints/a.h5");
  EXPECT_EQ(value_of(store().checkpoint_paths()), std::vector<std::string>{"checkpoints/b.h5"});

  // Running, it keeps its checkpoint; finished, the checkpoint is handed over once for removal.
  EXPECT_TRUE(value_of(store().take_finished_checkpoints()).empty());
  value_of(store().complete(id, second.token, "results/1.h5", "{}", kStart + 6s));
  EXPECT_EQ(value_of(store().take_finished_checkpoints()), std::vector<std::string>{"checkpoints/b.h5"});
  EXPECT_TRUE(value_of(store().take_finished_checkpoints()).empty());
  EXPECT_FALSE(job(id).checkpoint_path);
}

TEST_P(JobStoreTest, AReleaseAfterACancelLeavesTheJobCancelled) {
  const JobId id = submit(1);
  const Claim claimed = claim();
  value_of(store().cancel(id, kStart + 1s));
  EXPECT_EQ(value_of(store().release(id, claimed.token, "SIGTERM", kStart + 2s)).state, JobState::cancelled);
  expect_code(store().release(id, "no-such-token", "SIGTERM", kStart + 2s).status(), StatusCode::aborted);
}

TEST_P(JobStoreTest, CancelledQueuedJobIsNeverClaimed) {
  const JobId id = submit(1);
  const Job cancelled = value_of(store().cancel(id, kStart + 1s));
  EXPECT_EQ(cancelled.state, JobState::cancelled);
  EXPECT_EQ(cancelled.updated_at, kStart + 1s);
  EXPECT_FALSE(value_of(store().claim("worker-a", kCode, kLease, kStart + 2s)));
}

TEST_P(JobStoreTest, CancellingARunningJobReachesTheNextHeartbeat) {
  const JobId id = submit(1);
  const Claim claimed = claim();
  EXPECT_EQ(value_of(store().cancel(id, kStart + 1s)).state, JobState::cancelled);

  const HeartbeatReply reply = value_of(store().heartbeat(id, claimed.token, kStart + 2s));
  EXPECT_TRUE(reply.cancelled);
  expect_code(store().complete(id, claimed.token, "r.h5", "{}", kStart + 3s).status(), StatusCode::failed_precondition);
  expect_code(store().fail(id, claimed.token, "stopped", Failure::retryable, kStart + 3s).status(),
              StatusCode::failed_precondition);
  EXPECT_TRUE(value_of(store().requeue_expired(kStart + 1h)).requeued.empty());
  EXPECT_EQ(job(id).state, JobState::cancelled);
  EXPECT_FALSE(job(id).result_path);
}

TEST_P(JobStoreTest, IllegalTransitionsAreRefused) {
  const JobId succeeded = run_to_success(1);
  const JobId queued = submit(2);
  const JobId running = submit(3);
  ASSERT_EQ(claim().job.id, queued);  // the oldest first
  ASSERT_EQ(claim().job.id, running);
  const JobId cancelled = submit(4);
  value_of(store().cancel(cancelled, kStart));

  expect_code(store().cancel(succeeded, kStart).status(), StatusCode::failed_precondition);
  expect_code(store().cancel(cancelled, kStart).status(), StatusCode::failed_precondition);
  expect_code(store().retry(succeeded, kStart).status(), StatusCode::failed_precondition);
  expect_code(store().retry(running, kStart).status(), StatusCode::failed_precondition);
  const JobId waiting = submit(5);
  expect_code(store().retry(waiting, kStart).status(), StatusCode::failed_precondition);
  EXPECT_NE(store().cancel(succeeded, kStart).status().message().find("is succeeded"), std::string::npos);

  const JobId missing{999};
  expect_code(store().get(missing).status(), StatusCode::not_found);
  expect_code(store().cancel(missing, kStart).status(), StatusCode::not_found);
  expect_code(store().retry(missing, kStart).status(), StatusCode::not_found);
  expect_code(store().cancel(SweepId{999}, kStart).status(), StatusCode::not_found);
  expect_code(store().retry(SweepId{999}, kStart).status(), StatusCode::not_found);

  EXPECT_EQ(job(succeeded).state, JobState::succeeded);
  EXPECT_EQ(job(running).state, JobState::running);
  EXPECT_EQ(job(waiting).state, JobState::queued);
}

TEST_P(JobStoreTest, RetryQueuesFailedAndCancelledJobsAgainWithAFreshRetryBudget) {
  const JobId failed = submit(1);
  const Claim claimed = claim();
  value_of(store().fail(failed, claimed.token, "bad scene", Failure::permanent, kStart));
  const JobId cancelled = submit(2);
  value_of(store().cancel(cancelled, kStart));

  const Job retried = value_of(store().retry(failed, kStart + 1s));
  EXPECT_EQ(retried.state, JobState::queued);
  EXPECT_EQ(retried.failed_attempts, 0);
  EXPECT_FALSE(retried.failure_reason);
  EXPECT_EQ(value_of(store().retry(cancelled, kStart + 1s)).state, JobState::queued);
  EXPECT_EQ(claim().job.id, failed);
  EXPECT_EQ(claim().job.id, cancelled);
}

TEST_P(JobStoreTest, AnIdenticalSceneReturnsTheStoredResultUnlessForced) {
  const JobId original = run_to_success(1);
  const Submitted again = value_of(store().submit(scene(1), std::nullopt, false, kStart + 1min));
  EXPECT_TRUE(again.reused);
  EXPECT_EQ(again.job.id, original);
  EXPECT_EQ(again.job.result_path, "results/1.h5");

  const Submitted forced = value_of(store().submit(scene(1), std::nullopt, true, kStart + 1min));
  EXPECT_FALSE(forced.reused);
  EXPECT_NE(forced.job.id, original);
  EXPECT_EQ(forced.job.state, JobState::queued);
}

TEST_P(JobStoreTest, OnlyASucceededSceneIsReused) {
  const JobId queued = submit(1);
  const Submitted second = value_of(store().submit(scene(1), std::nullopt, false, kStart));
  EXPECT_FALSE(second.reused);
  EXPECT_NE(second.job.id, queued);
}

TEST_P(JobStoreTest, SweepCreatesOneJobPerSceneAndReusesStoredResults) {
  const JobId original = run_to_success(1);
  const std::vector<SceneToRun> scenes = {scene(1), scene(2), scene(3)};
  const Sweep sweep = value_of(store().create_sweep("axes { path: \"seed\" }", scenes, false, kStart + 1s));
  EXPECT_EQ(sweep.spec_text, "axes { path: \"seed\" }");
  EXPECT_EQ(sweep.created_at, kStart + 1s);
  EXPECT_EQ(sweep.job_count(), 3);
  EXPECT_EQ(sweep.jobs_in(JobState::queued), 2);
  EXPECT_EQ(sweep.jobs_in(JobState::succeeded), 1);

  const auto jobs = value_of(store().list({.sweep = sweep.id}));
  ASSERT_EQ(jobs.size(), 3u);
  EXPECT_EQ(jobs[0].state, JobState::succeeded);
  EXPECT_EQ(jobs[0].result_of, original);
  EXPECT_EQ(jobs[0].result_path, "results/1.h5");
  EXPECT_EQ(jobs[1].scene_hash, 1002u);
  for (const Job& j : jobs) EXPECT_EQ(j.sweep, sweep.id);

  const Sweep forced = value_of(store().create_sweep("again", scenes, true, kStart + 2s));
  EXPECT_EQ(forced.jobs_in(JobState::queued), 3);
}

TEST_P(JobStoreTest, SweepJobsKeepTheirPointAndValues) {
  // Point values are bytes (a serialized message), NUL included; a hash may use all 64 bits.
  const std::string values("\x0a\x00\xff", 3);
  const std::vector<SceneToRun> scenes = {
      {.text = "seed: 1\n", .resolved_text = "r1", .code_version = kCode, .hash = 1, .sweep_point = 0},
      {.text = "seed: 2\n", .resolved_text = "r2", .code_version = kCode, .hash = ~std::uint64_t{0},
       .sweep_point = 1, .point_values = values}};
  const Sweep sweep = value_of(store().create_sweep("spec", scenes, false, kStart));
  const auto jobs = value_of(store().list({.sweep = sweep.id}));
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[1].sweep_point, 1);
  EXPECT_EQ(jobs[1].point_values, values);
  EXPECT_EQ(jobs[1].scene_hash, ~std::uint64_t{0});
  const std::string id = to_string(jobs[1].id);  // "j" + the number (built apart: GCC 12's -Wrestrict bug)
  EXPECT_EQ(id.front(), 'j');
  EXPECT_EQ(id.substr(1), std::to_string(jobs[1].id.value));
  EXPECT_EQ(parse_job_id(to_string(jobs[1].id)), jobs[1].id);
  EXPECT_EQ(parse_sweep_id(to_string(sweep.id)), sweep.id);
  for (const char* bad : {"", "j", "j0", "j01", "s1x", "j-1", "1", "x1", "j99999999999999999999"})
    EXPECT_FALSE(parse_job_id(bad)) << bad;
  EXPECT_EQ(parse_job_id("j123456789012345678"), JobId{123456789012345678}) << "18 digits, the most";
  EXPECT_FALSE(parse_job_id("j1234567890123456789")) << "19 digits: a name, which the client reads as one too";
  EXPECT_FALSE(parse_sweep_id("j1"));
}

TEST_P(JobStoreTest, APermanentFailureKeepsItsPartialResultUntilRetried) {
  submit(1);
  const Claim claimed = claim();
  EXPECT_FALSE(value_of(store().attempt_committed(claimed.job.id, claimed.token)));
  const Job failed = value_of(
      store().fail(claimed.job.id, claimed.token, "unstable", Failure::permanent, kStart + 1s, "results/p.h5"));
  EXPECT_EQ(failed.state, JobState::failed);
  EXPECT_EQ(failed.result_path, "results/p.h5");
  expect_code(store().attempt_committed(claimed.job.id, claimed.token).status(), StatusCode::aborted);  // failed
  expect_code(store().attempt_committed(claimed.job.id, "other").status(), StatusCode::aborted);
  EXPECT_FALSE(value_of(store().retry(claimed.job.id, kStart + 2s)).result_path);
}

TEST_P(JobStoreTest, SweepCancelAndRetry) {
  const std::vector<SceneToRun> scenes = {scene(1), scene(2), scene(3)};
  const SweepId sweep = value_of(store().create_sweep("spec", scenes, false, kStart)).id;
  const Claim done = claim();
  value_of(store().complete(done.job.id, done.token, "r.h5", "{}", kStart));
  const Claim running = claim();

  const Sweep cancelled = value_of(store().cancel(sweep, kStart + 1s));
  EXPECT_EQ(cancelled.jobs_in(JobState::succeeded), 1);
  EXPECT_EQ(cancelled.jobs_in(JobState::cancelled), 2);
  EXPECT_TRUE(value_of(store().heartbeat(running.job.id, running.token, kStart + 2s)).cancelled);
  expect_code(store().cancel(sweep, kStart + 2s).status(), StatusCode::failed_precondition);

  const Sweep retried = value_of(store().retry(sweep, kStart + 3s));
  EXPECT_EQ(retried.jobs_in(JobState::queued), 2);
  EXPECT_EQ(retried.jobs_in(JobState::succeeded), 1);
  expect_code(store().retry(sweep, kStart + 4s).status(), StatusCode::failed_precondition);
}

// A page of sweeps is counted in one query for all its ids: each sweep gets its own jobs' states, also
// where the filter leaves out a sweep between two of the page's.
TEST_P(JobStoreTest, APageOfSweepsCountsEachSweepsOwnJobs) {
  const Labels page = {{"page", "yes"}};
  const SweepId first =
      value_of(store().create_sweep("a", std::vector{scene(1), scene(2)}, false, kStart, {}, {.labels = page})).id;
  const Claim done = claim();
  value_of(store().complete(done.job.id, done.token, "r.h5", "{}", kStart));
  const SweepId left_out =
      value_of(store().create_sweep("b", std::vector{scene(3), scene(4), scene(5)}, false, kStart)).id;
  value_of(store().cancel(left_out, kStart + 1s));
  const SweepId last =
      value_of(store().create_sweep("c", std::vector{scene(6)}, false, kStart, {}, {.labels = page})).id;

  const std::vector<Sweep> listed = value_of(store().list_sweeps({.labels = page}));
  ASSERT_EQ(listed.size(), 2u);
  EXPECT_EQ(listed[0].id, first);
  EXPECT_EQ(listed[0].jobs_in(JobState::succeeded), 1);
  EXPECT_EQ(listed[0].jobs_in(JobState::queued), 1);
  EXPECT_EQ(listed[0].job_count(), 2);
  EXPECT_EQ(listed[1].id, last);
  EXPECT_EQ(listed[1].jobs_in(JobState::queued), 1);
  EXPECT_EQ(listed[1].job_count(), 1) << "none of the left-out sweep's cancelled jobs";
  const std::vector<Sweep> all = value_of(store().list_sweeps({}));
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[1].jobs_in(JobState::cancelled), 3);
  EXPECT_EQ(all[1].job_count(), 3);
  for (const Sweep& sweep : all) {
    const Sweep alone = value_of(store().get(sweep.id));
    EXPECT_EQ(alone.job_counts, sweep.job_counts) << "a sweep got alone is counted as on a page";
  }
}

// A client's retry (the same request id) gets what its first submission made, for a day.
TEST_P(JobStoreTest, ARepeatedRequestIdReturnsWhatTheFirstSubmissionMade) {
  const JobId job = value_of(store().submit(scene(1), std::nullopt, true, kStart, "job-request")).job.id;
  const Submitted again = value_of(store().submit(scene(1), std::nullopt, true, kStart + 1s, "job-request"));
  EXPECT_EQ(again.job.id, job);
  EXPECT_FALSE(again.reused);
  const std::vector<SceneToRun> scenes{scene(2), scene(3)};
  const SweepId sweep = value_of(store().create_sweep("spec", scenes, false, kStart, "sweep-request")).id;
  EXPECT_EQ(value_of(store().create_sweep("spec", scenes, false, kStart + 1s, "sweep-request")).id, sweep);
  EXPECT_EQ(value_of(store().list({})).size(), 3u) << "no job queued twice";
  // Another request id, or none, is another submission.
  EXPECT_NE(value_of(store().create_sweep("spec", scenes, false, kStart + 2s, "other-request")).id, sweep);
  EXPECT_NE(value_of(store().submit(scene(1), std::nullopt, true, kStart + 2s)).job.id, job);
  // An id of a job is not one of a sweep.
  expect_code(store().create_sweep("spec", scenes, false, kStart + 3s, "job-request").status(),
              StatusCode::invalid_argument);
  // A day later the id is forgotten.
  EXPECT_NE(value_of(store().submit(scene(1), std::nullopt, true, kStart + 24h + 1s, "job-request")).job.id, job);
}

TEST_P(JobStoreTest, SubmitIntoASweep) {
  const SweepId sweep = value_of(store().create_sweep("spec", std::vector{scene(1)}, false, kStart)).id;
  const Job added = value_of(store().submit(scene(2), sweep, false, kStart)).job;
  EXPECT_EQ(added.sweep, sweep);
  EXPECT_EQ(value_of(store().get(sweep)).job_count(), 2);
  expect_code(store().submit(scene(3), SweepId{999}, false, kStart).status(), StatusCode::not_found);
}

TEST_P(JobStoreTest, TenThousandJobSweepIsCreatedAndListed) {
  std::vector<SceneToRun> scenes;
  for (int n = 0; n < 10'000; ++n) scenes.push_back(scene(n));
  const Sweep sweep = value_of(store().create_sweep("10k", scenes, false, kStart));
  EXPECT_EQ(sweep.jobs_in(JobState::queued), 10'000);

  const auto all = value_of(store().list({.sweep = sweep.id, .limit = 20'000}));
  ASSERT_EQ(all.size(), 10'000u);
  for (std::size_t i = 1; i < all.size(); ++i) ASSERT_LT(all[i - 1].id, all[i].id);
  EXPECT_EQ(all.back().scene_hash, 10'999u);

  const auto last_page = value_of(store().list({.sweep = sweep.id, .limit = 100, .offset = 9'950}));
  ASSERT_EQ(last_page.size(), 50u);
  EXPECT_EQ(last_page.front().id, all[9'950].id);
}

TEST_P(JobStoreTest, ListFiltersBySweepAndState) {
  const JobId alone = submit(1);
  const SweepId sweep = value_of(store().create_sweep("spec", std::vector{scene(2), scene(3)}, false, kStart)).id;
  ASSERT_EQ(claim().job.id, alone);
  const Claim in_sweep = claim();

  EXPECT_EQ(value_of(store().list({})).size(), 3u);
  const auto running = value_of(store().list({.state = JobState::running}));
  ASSERT_EQ(running.size(), 2u);
  const auto running_in_sweep = value_of(store().list({.sweep = sweep, .state = JobState::running}));
  ASSERT_EQ(running_in_sweep.size(), 1u);
  EXPECT_EQ(running_in_sweep[0].id, in_sweep.job.id);
  const auto queued_in_sweep = value_of(store().list({.sweep = sweep, .state = JobState::queued}));
  ASSERT_EQ(queued_in_sweep.size(), 1u);
  EXPECT_EQ(queued_in_sweep[0].scene_hash, 1003u);
  EXPECT_TRUE(value_of(store().list({.state = JobState::failed})).empty());
}

TEST_P(JobStoreTest, NamesAndLabelsAreKeptAndFilterJobsAndSweeps) {
  const Labels flow{{"campaign", "helix"}, {"owner", "ana"}};
  const Naming smoke{.name = "smoke", .labels = {{"owner", "ana"}}};
  const JobId named = value_of(store().submit(scene(1), std::nullopt, false, kStart, {}, smoke)).job.id;
  const JobId unnamed = submit(2);
  const Sweep sweep = value_of(store().create_sweep("spec", std::vector{scene(3), scene(4)}, false, kStart, "request-1",
                                                    {.name = "helix-study", .labels = flow}));
  EXPECT_EQ(sweep.name, "helix-study");
  EXPECT_EQ(sweep.labels, flow);

  const Job stored = job(named);
  EXPECT_EQ(stored.name, "smoke");
  EXPECT_EQ(stored.labels, smoke.labels);
  EXPECT_FALSE(job(unnamed).name);
  EXPECT_TRUE(job(unnamed).labels.empty());
  // A sweep's jobs carry its labels (by key), not its name.
  const auto sweep_jobs = value_of(store().list({.sweep = sweep.id}));
  ASSERT_EQ(sweep_jobs.size(), 2u);
  for (const Job& j : sweep_jobs) {
    EXPECT_EQ(j.labels, flow);
    EXPECT_FALSE(j.name);
  }

  const auto ids = [](const std::vector<Job>& jobs) {
    std::vector<JobId> result;
    for (const Job& j : jobs) result.push_back(j.id);
    return result;
  };
  EXPECT_EQ(ids(value_of(store().list({.name = "smoke"}))), std::vector{named});
  EXPECT_TRUE(value_of(store().list({.name = "helix-study"})).empty()) << "a sweep's name is not its jobs'";
  EXPECT_EQ(value_of(store().list({.labels = {{"owner", "ana"}}})).size(), 3u);
  EXPECT_EQ(ids(value_of(store().list({.labels = flow}))), ids(sweep_jobs)) << "every label must match";
  EXPECT_TRUE(value_of(store().list({.labels = {{"owner", "bob"}}})).empty());
  EXPECT_TRUE(value_of(store().list({.name = "smoke", .labels = {{"campaign", "helix"}}})).empty());

  const Sweep other = value_of(store().create_sweep("spec", std::vector{scene(5)}, false, kStart, {},
                                                    {.labels = {{"owner", "bob"}}}));
  EXPECT_EQ(value_of(store().list_sweeps({})).size(), 2u);
  const auto by_name = value_of(store().list_sweeps({.name = "helix-study"}));
  ASSERT_EQ(by_name.size(), 1u);
  EXPECT_EQ(by_name[0].id, sweep.id);
  EXPECT_EQ(by_name[0].jobs_in(JobState::queued), 2);
  const auto by_label = value_of(store().list_sweeps({.labels = {{"owner", "bob"}}}));
  ASSERT_EQ(by_label.size(), 1u);
  EXPECT_EQ(by_label[0].id, other.id);
  EXPECT_FALSE(by_label[0].name);

  // A sweep's name is unique; a repeated request is still answered with its sweep.
  const Status taken =
      store().create_sweep("spec", std::vector{scene(6)}, false, kStart, {}, {.name = "helix-study"}).status();
  expect_code(taken, StatusCode::failed_precondition);
  EXPECT_NE(taken.message().find(to_string(sweep.id)), std::string::npos) << taken.message();
  EXPECT_EQ(value_of(store().create_sweep("spec", std::vector{scene(3)}, false, kStart, "request-1",
                                          {.name = "helix-study"})).id,
            sweep.id);
  // A job's name need not be unique.
  EXPECT_NE(value_of(store().submit(scene(7), std::nullopt, false, kStart, {}, smoke)).job.id, named);
}

TEST_P(JobStoreTest, EraseRemovesAJobAndReturnsItsFiles) {
  const JobId done = run_to_success(1);
  const Erased erased = value_of(store().erase(done, false, kStart + 2s));
  EXPECT_EQ(erased.jobs, std::vector{done});
  EXPECT_EQ(erased.files, std::vector<std::string>{"results/1.h5"});
  expect_code(store().get(done).status(), StatusCode::not_found);
  expect_code(store().erase(done, false, kStart + 3s).status(), StatusCode::not_found);
  EXPECT_TRUE(value_of(store().result_paths()).empty());
  // Its scene is no stored result any more: submitted again, it is queued.
  EXPECT_FALSE(value_of(store().submit(scene(1), std::nullopt, false, kStart + 4s)).reused);
}

TEST_P(JobStoreTest, EraseRefusesUnfinishedJobsUnlessForcedAndJobsOfASweep) {
  const JobId queued = submit(1);
  const Status refused = store().erase(queued, false, kStart).status();
  expect_code(refused, StatusCode::failed_precondition);
  EXPECT_NE(refused.message().find("queued or running"), std::string::npos) << refused.message();
  EXPECT_EQ(job(queued).state, JobState::queued) << "a refused erase changes nothing";
  EXPECT_EQ(value_of(store().erase(queued, true, kStart)).jobs, std::vector{queued});
  EXPECT_FALSE(value_of(store().claim("worker-a", kCode, kLease, kStart))) << "nothing is left to claim";

  // A running job with a checkpoint: forced, its checkpoint goes too, and its worker's next call finds no job.
  const JobId running = submit(2);
  const Claim claimed = claim();
  value_of(store().record_checkpoint(running, claimed.token, "checkpoints/2.ckpt", 10, 0.1, kStart + 1s));
  expect_code(store().erase(running, false, kStart + 2s).status(), StatusCode::failed_precondition);
  EXPECT_EQ(value_of(store().erase(running, true, kStart + 2s)).files, std::vector<std::string>{"checkpoints/2.ckpt"});
  expect_code(store().heartbeat(running, claimed.token, kStart + 3s).status(), StatusCode::not_found);
  EXPECT_TRUE(value_of(store().checkpoint_paths()).empty());

  const Sweep sweep = value_of(store().create_sweep("spec", std::vector{scene(3)}, false, kStart));
  const JobId point = value_of(store().list({.sweep = sweep.id}))[0].id;
  value_of(store().cancel(point, kStart));
  const Status of_sweep = store().erase(point, true, kStart).status();
  expect_code(of_sweep, StatusCode::failed_precondition);
  EXPECT_NE(of_sweep.message().find("only with its sweep"), std::string::npos) << of_sweep.message();
}

TEST_P(JobStoreTest, EraseKeepsAResultFileThatAnotherJobStillNames) {
  const JobId original = run_to_success(1);
  const Sweep sweep = value_of(store().create_sweep("spec", std::vector{scene(1), scene(2)}, false, kStart + 2s,
                                                    "request-1", {.name = "study", .labels = {{"k", "v"}}}));
  const auto points = value_of(store().list({.sweep = sweep.id}));
  ASSERT_EQ(points[0].result_of, original);

  // The original goes; the sweep's job that reused it keeps the file, naming no job as its origin.
  EXPECT_TRUE(value_of(store().erase(original, false, kStart + 3s)).files.empty());
  const Job reuser = job(points[0].id);
  EXPECT_EQ(reuser.result_path, "results/1.h5");
  EXPECT_FALSE(reuser.result_of);

  // The sweep goes with its jobs (the queued one forced), the file, its name and its request id.
  expect_code(store().erase(sweep.id, false, kStart + 4s).status(), StatusCode::failed_precondition);
  const Erased erased = value_of(store().erase(sweep.id, true, kStart + 4s));
  EXPECT_EQ(erased.jobs, (std::vector{points[0].id, points[1].id}));
  EXPECT_EQ(erased.files, std::vector<std::string>{"results/1.h5"});
  expect_code(store().get(sweep.id).status(), StatusCode::not_found);
  EXPECT_TRUE(value_of(store().list({})).empty());
  EXPECT_TRUE(value_of(store().list_sweeps({})).empty());
  EXPECT_TRUE(value_of(store().list({.labels = {{"k", "v"}}})).empty());
  const Sweep again = value_of(store().create_sweep("spec", std::vector{scene(2)}, false, kStart + 5s, "request-1",
                                                    {.name = "study"}));
  EXPECT_NE(again.id, sweep.id) << "the name and the request id are free again";
  expect_code(store().erase(SweepId{999}, true, kStart).status(), StatusCode::not_found);
}

TEST_P(JobStoreTest, MalformedRequestsAreRefused) {
  submit(1);
  expect_code(store().claim("", kCode, kLease, kStart).status(), StatusCode::invalid_argument);
  expect_code(store().claim("worker-a", "", kLease, kStart).status(), StatusCode::invalid_argument);
  expect_code(store().claim("worker-a", kCode, 0s, kStart).status(), StatusCode::invalid_argument);
  expect_code(store().submit({.text = "seed: 1"}, std::nullopt, false, kStart).status(), StatusCode::invalid_argument);
  SceneToRun without_code = scene(3);
  without_code.code_version.clear();
  expect_code(store().submit(without_code, std::nullopt, false, kStart).status(), StatusCode::invalid_argument);
  expect_code(store().create_sweep("spec", {}, false, kStart).status(), StatusCode::invalid_argument);
  expect_code(store().create_sweep("spec", std::vector{scene(2), SceneToRun{.text = "x"}}, false, kStart).status(),
              StatusCode::invalid_argument);
  expect_code(store().list({.limit = -1}).status(), StatusCode::invalid_argument);
  const Claim claimed = claim();
  expect_code(store().complete(claimed.job.id, claimed.token, "", "{}", kStart).status(), StatusCode::invalid_argument);
  // A refused sweep left nothing behind.
  EXPECT_EQ(value_of(store().list({})).size(), 1u);
}

INSTANTIATE_TEST_SUITE_P(Configurations, JobStoreTest,
                         ::testing::Values(StoreConfig{"file_full", false, sqlite::Synchronous::full},
                                           StoreConfig{"file_normal", false, sqlite::Synchronous::normal},
                                           StoreConfig{"in_memory", true, sqlite::Synchronous::full}),
                         [](const auto& info) { return info.param.name; });

// What only a file shows: durability and the schema version.
class JobStoreFileTest : public ::testing::Test {
 protected:
  void TearDown() override { expect_intact(path_); }
  JobStore open_store() { return value_of(JobStore::open(path_, {})); }
  // The database file as `sql` leaves it, a schema of some earlier version, say.
  void write_database(const char* sql) {
    auto db = value_of(sqlite::Database::open(path_, {}));
    const Status written = db.execute(sql);
    ASSERT_TRUE(written.ok()) << written.message();
  }
  ScratchDir scratch_;
  std::filesystem::path path_ = scratch_ / "jobs.db";
};

TEST_F(JobStoreFileTest, ReopeningTheFileKeepsEverything) {
  JobId succeeded, running, cancelled;
  SweepId sweep;
  std::string running_token;
  {
    JobStore store = open_store();
    succeeded = value_of(store.submit(scene(1), std::nullopt, false, kStart)).job.id;
    running = value_of(store.submit(scene(2), std::nullopt, false, kStart)).job.id;
    cancelled = value_of(store.submit(scene(3), std::nullopt, false, kStart)).job.id;
    const Claim first = *value_of(store.claim("worker-a", kCode, kLease, kStart));
    value_of(store.complete(first.job.id, first.token, "r1.h5", R"({"q": 1})", kStart + 1s));
    running_token = value_of(store.claim("worker-b", kCode, kLease, kStart + 2s))->token;
    value_of(store.cancel(cancelled, kStart + 3s));
    sweep = value_of(store.create_sweep("spec", std::vector{scene(4), scene(5)}, false, kStart + 4s)).id;
  }
  JobStore store = open_store();
  const Job done = value_of(store.get(succeeded));
  EXPECT_EQ(done.state, JobState::succeeded);
  EXPECT_EQ(done.result_path, "r1.h5");
  EXPECT_EQ(done.summary_json, R"({"q": 1})");
  const Job still_running = value_of(store.get(running));
  EXPECT_EQ(still_running.state, JobState::running);
  EXPECT_EQ(still_running.worker_id, "worker-b");
  EXPECT_EQ(still_running.lease_expires_at, kStart + 2s + kLease);
  EXPECT_EQ(value_of(store.get(cancelled)).state, JobState::cancelled);
  EXPECT_EQ(value_of(store.get(sweep)).jobs_in(JobState::queued), 2);
  // The worker's attempt survives the restart: its token still holds.
  EXPECT_FALSE(value_of(store.heartbeat(running, running_token, kStart + 10s)).cancelled);
  EXPECT_TRUE(value_of(store.submit(scene(1), std::nullopt, false, kStart + 11s)).reused);
}

TEST_F(JobStoreFileTest, ANewerSchemaVersionIsRefused) {
  open_store();
  ASSERT_NO_FATAL_FAILURE(write_database("PRAGMA user_version = 6"));
  const Status refused = JobStore::open(path_, {}).status();
  expect_code(refused, StatusCode::failed_precondition);
  EXPECT_NE(refused.message().find("schema version 6"), std::string::npos) << refused.message();
  EXPECT_NE(refused.message().find("newer"), std::string::npos) << refused.message();
}

int schema_version(const std::filesystem::path& path) {
  auto db = value_of(sqlite::Database::open(path, {}));
  auto version = value_of(db.prepare("PRAGMA user_version"));
  if (!value_of(version.step())) throw std::runtime_error("no user_version");
  return version.column<int>(0);
}

// The tables as schema version 2 kept them, with three jobs: one succeeded, one running under an attempt,
// one queued; all of code 0.1.0, which their hashes cover.
constexpr const char* kVersion2Database = R"sql(
CREATE TABLE sweeps (id INTEGER PRIMARY KEY, spec_text TEXT NOT NULL, created_at INTEGER NOT NULL);
CREATE TABLE jobs (
  id INTEGER PRIMARY KEY, sweep_id INTEGER REFERENCES sweeps(id), sweep_point INTEGER NOT NULL DEFAULT 0,
  point_values BLOB NOT NULL DEFAULT x'',
  state TEXT NOT NULL CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  scene_text TEXT NOT NULL, resolved_text TEXT NOT NULL, scene_hash INTEGER NOT NULL,
  failed_attempts INTEGER NOT NULL DEFAULT 0, failure_reason TEXT, result_path TEXT, summary_json TEXT,
  result_of INTEGER REFERENCES jobs(id), latest_attempt INTEGER REFERENCES attempts(id),
  created_at INTEGER NOT NULL, updated_at INTEGER NOT NULL);
CREATE TABLE attempts (
  id INTEGER PRIMARY KEY, job_id INTEGER NOT NULL REFERENCES jobs(id), token TEXT NOT NULL UNIQUE,
  worker_id TEXT NOT NULL, lease_ms INTEGER NOT NULL, started_at INTEGER NOT NULL,
  lease_expires_at INTEGER NOT NULL, ended_at INTEGER,
  outcome TEXT CHECK (outcome IN ('succeeded', 'failed', 'lost', 'cancelled')), failure_reason TEXT);
CREATE INDEX jobs_queued ON jobs(id) WHERE state = 'queued';
CREATE INDEX jobs_by_sweep ON jobs(sweep_id, state);
CREATE INDEX jobs_succeeded_by_hash ON jobs(scene_hash) WHERE state = 'succeeded';
CREATE INDEX attempts_running_by_lease ON attempts(lease_expires_at) WHERE outcome IS NULL;
INSERT INTO jobs (id, state, scene_text, resolved_text, scene_hash, result_path, summary_json, created_at,
                  updated_at)
  VALUES (1, 'succeeded', 'seed: 1', 'seed: 1 resolved', 1001, 'results/1.h5', '{}', 1800000000000,
          1800000001000);
INSERT INTO jobs (id, state, scene_text, resolved_text, scene_hash, created_at, updated_at)
  VALUES (2, 'running', 'seed: 2', 'seed: 2 resolved', 1002, 1800000000000, 1800000000000);
INSERT INTO jobs (id, state, scene_text, resolved_text, scene_hash, created_at, updated_at)
  VALUES (3, 'queued', 'seed: 3', 'seed: 3 resolved', 1003, 1800000000000, 1800000000000);
INSERT INTO attempts (id, job_id, token, worker_id, lease_ms, started_at, lease_expires_at)
  VALUES (1, 2, 'token-2', 'worker-a', 30000, 1800000000000, 1800000030000);
UPDATE jobs SET latest_attempt = 1 WHERE id = 2;
PRAGMA user_version = 2;
)sql";

TEST_F(JobStoreFileTest, AVersion2DatabaseIsUpgradedInPlaceWithItsJobsOfTheLegacyCode) {
  ASSERT_NO_FATAL_FAILURE(write_database(kVersion2Database));
  {
    JobStore store = open_store();
    for (const Job& job : value_of(store.list({}))) EXPECT_EQ(job.code_version, JobStore::kLegacyCodeVersion);
    const std::vector<CodeBacklog> backlog = value_of(store.backlog_by_code());
    ASSERT_EQ(backlog.size(), 1u);
    EXPECT_EQ(backlog[0].code_version, JobStore::kLegacyCodeVersion);
    EXPECT_EQ(backlog[0].queued, 1);
    EXPECT_EQ(backlog[0].running, 1);
    // The queued job waits for a worker of its code; the running attempt goes on.
    EXPECT_FALSE(value_of(store.claim("worker-b", kCode, kLease, kStart)));
    const auto claimed = value_of(store.claim("worker-b", JobStore::kLegacyCodeVersion, kLease, kStart));
    ASSERT_TRUE(claimed);
    EXPECT_EQ(claimed->job.id, JobId{3});
    EXPECT_FALSE(value_of(store.heartbeat(JobId{2}, "token-2", kStart + 1s)).cancelled);
    // A new job is of the code it is submitted under, beside the old ones.
    EXPECT_EQ(value_of(store.submit(scene(4), std::nullopt, false, kStart)).job.code_version, kCode);
    // The rebuilt attempts table takes the new outcome, and the old attempts with their foreign keys.
    EXPECT_FALSE(value_of(store.get(JobId{2})).checkpoint_path);
    const Job released = value_of(store.release(JobId{2}, "token-2", "SIGTERM", kStart + 2s));
    EXPECT_EQ(released.state, JobState::queued);
    EXPECT_EQ(released.releases, 1);
    // Version 4's lost-worker count and request ids.
    EXPECT_EQ(released.lost_workers, 0);
    const JobId first = value_of(store.submit(scene(5), std::nullopt, false, kStart, "request-1")).job.id;
    EXPECT_EQ(value_of(store.submit(scene(5), std::nullopt, false, kStart + 1s, "request-1")).job.id, first);
    expect_code(store.check_integrity(), StatusCode::ok);
  }
  auto db = value_of(sqlite::Database::open(path_, {}));
  auto violations = value_of(db.prepare("PRAGMA foreign_key_check"));
  EXPECT_FALSE(value_of(violations.step())) << "no foreign key dangles after the rebuild";
  EXPECT_EQ(schema_version(path_), JobStore::kSchemaVersion);
}

// The tables as pipeflow 0.1.0 wrote them (schema version 1), with a sweep of two jobs: one succeeded,
// one running under an attempt.
constexpr const char* kVersion1Database = R"sql(
CREATE TABLE sweeps (id INTEGER PRIMARY KEY, spec_text TEXT NOT NULL, created_at INTEGER NOT NULL);
CREATE TABLE jobs (
  id INTEGER PRIMARY KEY, sweep_id INTEGER REFERENCES sweeps(id), sweep_point INTEGER NOT NULL DEFAULT 0,
  point_values TEXT NOT NULL DEFAULT '',
  state TEXT NOT NULL CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  scene_text TEXT NOT NULL, scene_hash TEXT NOT NULL, failed_attempts INTEGER NOT NULL DEFAULT 0,
  failure_reason TEXT, result_path TEXT, summary_json TEXT, result_of INTEGER REFERENCES jobs(id),
  latest_attempt INTEGER REFERENCES attempts(id), created_at INTEGER NOT NULL, updated_at INTEGER NOT NULL);
CREATE TABLE attempts (
  id INTEGER PRIMARY KEY, job_id INTEGER NOT NULL REFERENCES jobs(id), token TEXT NOT NULL UNIQUE,
  worker_id TEXT NOT NULL, lease_ms INTEGER NOT NULL, started_at INTEGER NOT NULL,
  lease_expires_at INTEGER NOT NULL, ended_at INTEGER,
  outcome TEXT CHECK (outcome IN ('succeeded', 'failed', 'lost', 'cancelled')), failure_reason TEXT);
CREATE INDEX jobs_queued ON jobs(id) WHERE state = 'queued';
CREATE INDEX jobs_by_sweep ON jobs(sweep_id, state);
CREATE INDEX jobs_succeeded_by_hash ON jobs(scene_hash) WHERE state = 'succeeded';
CREATE INDEX attempts_running_by_lease ON attempts(lease_expires_at) WHERE outcome IS NULL;
INSERT INTO sweeps VALUES (1, 'spec', 1800000000000);
INSERT INTO jobs (id, sweep_id, sweep_point, point_values, state, scene_text, scene_hash, result_path,
                  summary_json, created_at, updated_at)
  VALUES (1, 1, 0, 'seed=1' || char(10), 'succeeded', 'seed: 1', '00000000000003e9', 'results/1.h5', '{}',
          1800000000000, 1800000001000);
INSERT INTO jobs (id, sweep_id, sweep_point, point_values, state, scene_text, scene_hash, created_at,
                  updated_at)
  VALUES (2, 1, 1, 'seed=2' || char(10), 'running', 'seed: 2', '00000000000003ea', 1800000000000,
          1800000000000);
INSERT INTO attempts (id, job_id, token, worker_id, lease_ms, started_at, lease_expires_at)
  VALUES (1, 2, 'token-2', 'worker-a', 30000, 1800000000000, 1800000030000);
UPDATE jobs SET latest_attempt = 1 WHERE id = 2;
PRAGMA user_version = 1;
)sql";

TEST_F(JobStoreFileTest, AVersion1DatabaseIsUpgradedInPlace) {
  ASSERT_NO_FATAL_FAILURE(write_database(kVersion1Database));
  const Status refused = JobStore::open(path_, {}).status();
  expect_code(refused, StatusCode::failed_precondition);
  EXPECT_NE(refused.message().find("schema version 1"), std::string::npos) << refused.message();

  std::vector<std::string> seen;
  JobStore::Options options;
  options.upgrade_version1 = [&](const JobStore::Version1Job& old) -> Result<SceneToRun> {
    seen.push_back(old.scene_text + "|" + old.point_values_text);
    return SceneToRun{.resolved_text = old.scene_text + " resolved", .hash = 7 + seen.size(),
                      .point_values = "values of " + old.point_values_text};
  };
  {
    JobStore store = value_of(JobStore::open(path_, options));
    EXPECT_EQ(seen, (std::vector<std::string>{"seed: 1|seed=1\n", "seed: 2|seed=2\n"}));
    const Job done = value_of(store.get(JobId{1}));
    EXPECT_EQ(done.state, JobState::succeeded);
    EXPECT_EQ(done.scene_text, "seed: 1");
    EXPECT_EQ(done.resolved_text, "seed: 1 resolved");
    EXPECT_EQ(done.scene_hash, 8u);
    EXPECT_EQ(done.point_values, "values of seed=1\n");
    EXPECT_EQ(done.result_path, "results/1.h5");
    EXPECT_EQ(done.code_version, JobStore::kLegacyCodeVersion);
    // The running attempt is still the job's: its token holds, and reuse finds the succeeded job by its
    // new hash.
    EXPECT_FALSE(value_of(store.heartbeat(JobId{2}, "token-2", kStart + 1s)).cancelled);
    EXPECT_TRUE(value_of(store.submit({.text = "seed: 1", .resolved_text = "r", .code_version = kCode, .hash = 8},
                                      std::nullopt, false, kStart + 2s))
                    .reused);
  }
  // Upgraded once, through version 2 to 3: the next open reads version 3 without calling the upgrade.
  EXPECT_EQ(schema_version(path_), JobStore::kSchemaVersion);
  seen.clear();
  open_store();
  EXPECT_TRUE(seen.empty());
}

TEST_F(JobStoreFileTest, AnUpgradeThatFailsLeavesVersion1Untouched) {
  ASSERT_NO_FATAL_FAILURE(write_database(kVersion1Database));
  JobStore::Options options;
  options.upgrade_version1 = [](const JobStore::Version1Job&) -> Result<SceneToRun> {
    return Status(StatusCode::failed_precondition, "the stored scene no longer loads");
  };
  const Status refused = JobStore::open(path_, options).status();
  expect_code(refused, StatusCode::failed_precondition);
  EXPECT_NE(refused.message().find("job j1"), std::string::npos) << refused.message();
  EXPECT_EQ(schema_version(path_), 1);
}

// The tables as schema version 4 kept them, with a sweep of one succeeded job, a job running under an
// attempt, and a remembered request id.
constexpr const char* kVersion4Database = R"sql(
CREATE TABLE sweeps (id INTEGER PRIMARY KEY, spec_text TEXT NOT NULL, created_at INTEGER NOT NULL);
CREATE TABLE jobs (
  id INTEGER PRIMARY KEY, sweep_id INTEGER REFERENCES sweeps(id), sweep_point INTEGER NOT NULL DEFAULT 0,
  point_values BLOB NOT NULL DEFAULT x'',
  state TEXT NOT NULL CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  scene_text TEXT NOT NULL, resolved_text TEXT NOT NULL, code_version TEXT NOT NULL, scene_hash INTEGER NOT NULL,
  failed_attempts INTEGER NOT NULL DEFAULT 0, failure_reason TEXT, result_path TEXT, summary_json TEXT,
  result_of INTEGER REFERENCES jobs(id), latest_attempt INTEGER REFERENCES attempts(id),
  created_at INTEGER NOT NULL, updated_at INTEGER NOT NULL, checkpoint_path TEXT, checkpoint_step INTEGER,
  checkpoint_time REAL, releases INTEGER NOT NULL DEFAULT 0, lost_workers INTEGER NOT NULL DEFAULT 0);
CREATE TABLE submit_requests (
  request_id TEXT PRIMARY KEY, job_id INTEGER REFERENCES jobs(id), sweep_id INTEGER REFERENCES sweeps(id),
  reused INTEGER NOT NULL, created_at INTEGER NOT NULL);
CREATE TABLE attempts (
  id INTEGER PRIMARY KEY, job_id INTEGER NOT NULL REFERENCES jobs(id), token TEXT NOT NULL UNIQUE,
  worker_id TEXT NOT NULL, lease_ms INTEGER NOT NULL, started_at INTEGER NOT NULL,
  lease_expires_at INTEGER NOT NULL, ended_at INTEGER,
  outcome TEXT CHECK (outcome IN ('succeeded', 'failed', 'lost', 'cancelled', 'released')), failure_reason TEXT);
CREATE INDEX jobs_queued ON jobs(code_version, id) WHERE state = 'queued';
CREATE INDEX jobs_by_sweep ON jobs(sweep_id, state);
CREATE INDEX jobs_succeeded_by_hash ON jobs(scene_hash) WHERE state = 'succeeded';
CREATE INDEX jobs_with_checkpoint ON jobs(id) WHERE checkpoint_path IS NOT NULL;
CREATE INDEX attempts_running_by_lease ON attempts(lease_expires_at) WHERE outcome IS NULL;
INSERT INTO sweeps VALUES (1, 'spec', 1800000000000);
INSERT INTO jobs (id, sweep_id, state, scene_text, resolved_text, code_version, scene_hash, result_path,
                  summary_json, created_at, updated_at)
  VALUES (1, 1, 'succeeded', 'seed: 1', 'seed: 1 resolved', 'code-a', 1001, 'results/1.h5', '{}', 1800000000000,
          1800000001000);
INSERT INTO jobs (id, state, scene_text, resolved_text, code_version, scene_hash, checkpoint_path,
                  checkpoint_step, checkpoint_time, created_at, updated_at)
  VALUES (2, 'running', 'seed: 2', 'seed: 2 resolved', 'code-a', 1002, 'checkpoints/2.ckpt', 10, 0.1,
          1800000000000, 1800000000000);
INSERT INTO attempts (id, job_id, token, worker_id, lease_ms, started_at, lease_expires_at)
  VALUES (1, 2, 'token-2', 'worker-a', 30000, 1800000000000, 1800000030000);
UPDATE jobs SET latest_attempt = 1 WHERE id = 2;
INSERT INTO submit_requests VALUES ('request-1', 2, NULL, 0, 1800000000000);
PRAGMA user_version = 4;
)sql";

TEST_F(JobStoreFileTest, AVersion4DatabaseIsUpgradedInPlaceToNamesAndLabels) {
  ASSERT_NO_FATAL_FAILURE(write_database(kVersion4Database));
  {
    JobStore store = open_store();
    const auto jobs = value_of(store.list({}));
    ASSERT_EQ(jobs.size(), 2u);
    for (const Job& old : jobs) {
      EXPECT_FALSE(old.name);
      EXPECT_TRUE(old.labels.empty());
    }
    const Sweep old_sweep = value_of(store.get(SweepId{1}));
    EXPECT_FALSE(old_sweep.name);
    EXPECT_EQ(old_sweep.jobs_in(JobState::succeeded), 1);
    // The running attempt goes on; new jobs and sweeps take names and labels beside the old ones.
    EXPECT_FALSE(value_of(store.heartbeat(JobId{2}, "token-2", kStart + 1s)).cancelled);
    const Naming naming{.name = "new", .labels = {{"k", "v"}}};
    const Job named = value_of(store.submit(scene(3), std::nullopt, false, kStart, {}, naming)).job;
    EXPECT_EQ(value_of(store.list({.labels = {{"k", "v"}}})).size(), 1u);
    EXPECT_EQ(named.name, "new");
    value_of(store.create_sweep("spec", std::vector{scene(4)}, false, kStart, {}, {.name = "named-sweep"}));
    EXPECT_EQ(value_of(store.list_sweeps({.name = "named-sweep"})).size(), 1u);
    // The old rows erase with their files, attempts and request ids.
    EXPECT_EQ(value_of(store.erase(JobId{2}, true, kStart + 2s)).files, std::vector<std::string>{"checkpoints/2.ckpt"});
    EXPECT_EQ(value_of(store.erase(SweepId{1}, false, kStart + 2s)).files, std::vector<std::string>{"results/1.h5"});
    // The rebuilt tables never give an erased id again, not even the newest one.
    value_of(store.erase(named.id, true, kStart + 3s));
    value_of(store.erase(SweepId{2}, true, kStart + 3s));
    EXPECT_EQ(value_of(store.submit(scene(5), std::nullopt, false, kStart + 4s)).job.id, JobId{5});
    EXPECT_EQ(value_of(store.create_sweep("spec", std::vector{scene(6)}, false, kStart + 4s)).id, SweepId{3});
    expect_code(store.check_integrity(), StatusCode::ok);
  }
  auto db = value_of(sqlite::Database::open(path_, {}));
  auto violations = value_of(db.prepare("PRAGMA foreign_key_check"));
  EXPECT_FALSE(value_of(violations.step())) << "no foreign key dangles after the erases";
  EXPECT_EQ(schema_version(path_), JobStore::kSchemaVersion);
}

TEST_F(JobStoreFileTest, ADatabaseOfSomethingElseIsRefused) {
  ASSERT_NO_FATAL_FAILURE(write_database("CREATE TABLE notes (text TEXT)"));
  const Status refused = JobStore::open(path_, {}).status();
  expect_code(refused, StatusCode::failed_precondition);
  EXPECT_NE(refused.message().find("not a pipeflow database"), std::string::npos) << refused.message();
}

// The SQLite layer itself.
class SqliteTest : public ::testing::Test {
 protected:
  void TearDown() override { expect_intact(scratch_ / "t.db"); }
  sqlite::Database open(sqlite::Synchronous synchronous = sqlite::Synchronous::full) {
    return value_of(sqlite::Database::open(scratch_ / "t.db", {.synchronous = synchronous}));
  }
  static std::string text(sqlite::Database& db, const std::string& sql) {
    auto query = value_of(db.prepare(sql));
    if (!value_of(query.step())) throw std::runtime_error("no row from " + sql);
    return query.column<std::string>(0);
  }
  ScratchDir scratch_;
};

TEST_F(SqliteTest, OpensInWalModeWithTheRequestedSynchronousLevel) {
  auto full = open(sqlite::Synchronous::full);
  EXPECT_EQ(text(full, "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(text(full, "PRAGMA synchronous"), "2");
  EXPECT_EQ(text(full, "PRAGMA foreign_keys"), "1");
  auto normal = open(sqlite::Synchronous::normal);
  EXPECT_EQ(text(normal, "PRAGMA synchronous"), "1");
}

TEST_F(SqliteTest, ErrorsCarrySqlitesMessageAndTheSql) {
  auto db = open();
  const Status bad_sql = db.prepare("SELEC 1").status();
  expect_code(bad_sql, StatusCode::internal);
  EXPECT_NE(bad_sql.message().find("syntax error"), std::string::npos) << bad_sql.message();
  EXPECT_NE(bad_sql.message().find("SELEC 1"), std::string::npos) << bad_sql.message();

  ASSERT_TRUE(db.execute("CREATE TABLE t (x INTEGER NOT NULL)").ok());
  auto insert = value_of(db.prepare("INSERT INTO t (x) VALUES (:x)"));
  const Status null_x = insert.bind(":x", std::nullopt).run();
  EXPECT_NE(null_x.message().find("NOT NULL constraint failed: t.x"), std::string::npos) << null_x.message();
  EXPECT_NE(null_x.message().find("INSERT INTO t"), std::string::npos) << null_x.message();

  insert.reset();
  const Status unknown_name = insert.bind(":y", 1).run();
  EXPECT_NE(unknown_name.message().find("binding parameter 0"), std::string::npos) << unknown_name.message();
}

TEST_F(SqliteTest, BindsByIndexAndByNameAndReadsColumnsBack) {
  auto db = open();
  auto query = value_of(db.prepare("SELECT ?1, ?2, :text, :missing"));
  query.bind(1, std::int64_t{1} << 40).bind(2, 0.25).bind(":text", "it's").bind(":missing", std::nullopt);
  ASSERT_TRUE(value_of(query.step()));
  EXPECT_EQ(query.column<std::int64_t>(0), std::int64_t{1} << 40);
  EXPECT_EQ(query.column<double>(1), 0.25);
  EXPECT_EQ(query.column<std::string>(2), "it's");
  EXPECT_EQ(query.column<std::optional<std::string>>(3), std::nullopt);
  EXPECT_EQ(query.column<std::optional<std::int64_t>>(0), std::int64_t{1} << 40);
  EXPECT_FALSE(value_of(query.step()));
}

TEST_F(SqliteTest, TransactionRollsBackUnlessCommitted) {
  auto db = open();
  ASSERT_TRUE(db.execute("CREATE TABLE t (x INTEGER)").ok());
  {
    auto transaction = value_of(sqlite::Transaction::begin_immediate(db));
    ASSERT_TRUE(db.execute("INSERT INTO t VALUES (1)").ok());
  }
  EXPECT_EQ(text(db, "SELECT count(*) FROM t"), "0");
  {
    auto transaction = value_of(sqlite::Transaction::begin_immediate(db));
    ASSERT_TRUE(db.execute("INSERT INTO t VALUES (2)").ok());
    ASSERT_TRUE(transaction.commit().ok());
  }
  EXPECT_EQ(text(db, "SELECT group_concat(x) FROM t"), "2");
}

}  // namespace
}  // namespace pipeflow::server
