// The coordinator over a data directory, on clocks the test sets: leases follow the steady clock, not
// the wall clock; a start gives running jobs a full lease and removes the files no job names.
#include "coordinator.h"

#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <stdexcept>

#include "support/test_support.h"

namespace pipeflow::server {
namespace {

using namespace std::chrono_literals;
using testing::ScratchDir;

constexpr std::chrono::seconds kLease = 20s;
constexpr const char* kCode = "code-a";

template <class T>
T value_of(Result<T> result) {
  if (!result.ok()) throw std::runtime_error("unexpected error: " + result.status().message());
  return std::move(result).value();
}

// The wall and steady clocks, moved by the test only.
struct Clocks {
  std::atomic<std::chrono::system_clock::time_point> wall{
      std::chrono::system_clock::time_point(std::chrono::milliseconds(1'800'000'000'000))};
  std::atomic<std::chrono::steady_clock::time_point> steady{std::chrono::steady_clock::time_point(1000h)};
};

class CoordinatorTest : public ::testing::Test {
 protected:
  std::unique_ptr<Coordinator> open() {
    CoordinatorOptions options;
    options.data_dir = scratch_ / "data";
    options.lease = kLease;
    options.code_version = kCode;
    options.store.max_lost_workers = 2;
    options.wall_clock = [this] { return clocks_.wall.load(); };
    options.steady_clock = [this] { return clocks_.steady.load(); };
    return value_of(Coordinator::open(options));
  }
  static JobId submit(Coordinator& coordinator, int n) {
    const SceneToRun scene{.text = "seed: " + std::to_string(n), .resolved_text = "seed: " + std::to_string(n),
                           .code_version = kCode, .hash = static_cast<std::uint64_t>(n)};
    return value_of(coordinator.with_store([&](JobStore& store, Timestamp now) {
             return store.submit(scene, std::nullopt, false, now);
           })).job.id;
  }
  static Claim claim(Coordinator& coordinator) {
    auto claimed = value_of(coordinator.claim("worker-a", kCode, std::chrono::steady_clock::now(), [] { return false; }));
    if (!claimed) throw std::runtime_error("nothing to claim");
    return std::move(*claimed);
  }
  static JobState state(Coordinator& coordinator, JobId job) {
    return value_of(coordinator.with_store([&](JobStore& store, Timestamp) { return store.get(job); })).state;
  }

  ScratchDir scratch_;
  Clocks clocks_;
};

TEST_F(CoordinatorTest, LeasesFollowTheSteadyClockWhateverTheWallClockDoes) {
  auto coordinator = open();
  const JobId job = submit(*coordinator, 1);
  claim(*coordinator);
  // The system clock set an hour ahead: the worker is not presumed lost.
  clocks_.wall = clocks_.wall.load() + 1h;
  value_of(coordinator->requeue_lost());
  EXPECT_EQ(state(*coordinator, job), JobState::running);
  // Set two hours back, and the lease runs out on the steady clock: requeued all the same.
  clocks_.wall = clocks_.wall.load() - 2h;
  clocks_.steady = clocks_.steady.load() + kLease - 1ms;
  value_of(coordinator->requeue_lost());
  EXPECT_EQ(state(*coordinator, job), JobState::running);
  clocks_.steady = clocks_.steady.load() + 1ms;
  value_of(coordinator->requeue_lost());
  EXPECT_EQ(state(*coordinator, job), JobState::queued);
}

TEST_F(CoordinatorTest, AStartGivesRunningJobsAFullLeaseAfterTheWallClockJumped) {
  JobId job;
  {
    auto coordinator = open();
    job = submit(*coordinator, 1);
    claim(*coordinator);
  }
  // The server restarts an hour later by the wall clock, and on a steady clock that started again.
  clocks_.wall = clocks_.wall.load() + 1h;
  clocks_.steady = std::chrono::steady_clock::time_point(1h);
  auto coordinator = open();
  value_of(coordinator->requeue_lost());
  EXPECT_EQ(state(*coordinator, job), JobState::running);
  clocks_.steady = clocks_.steady.load() + kLease;
  value_of(coordinator->requeue_lost());
  EXPECT_EQ(state(*coordinator, job), JobState::queued);
}

// A job whose workers keep dying fails after max_lost_workers (2 here) instead of being requeued.
TEST_F(CoordinatorTest, AJobWhoseWorkersKeepGettingLostFails) {
  auto coordinator = open();
  const JobId job = submit(*coordinator, 1);
  // The maintenance thread may come first: what counts is the job's state.
  claim(*coordinator);
  clocks_.steady = clocks_.steady.load() + kLease;
  value_of(coordinator->requeue_lost());
  EXPECT_EQ(state(*coordinator, job), JobState::queued);
  claim(*coordinator);
  clocks_.steady = clocks_.steady.load() + kLease;
  value_of(coordinator->requeue_lost());
  const Job failed = value_of(coordinator->with_store([&](JobStore& store, Timestamp) { return store.get(job); }));
  EXPECT_EQ(failed.state, JobState::failed);
  EXPECT_EQ(failed.lost_workers, 2);
  EXPECT_EQ(failed.failed_attempts, 0);
  EXPECT_TRUE(failed.failure_reason && !failed.failure_reason->empty());
}

// A crash between a result's rename and its row's commit leaves a complete file that no job names: the
// next start removes it, and keeps the ones that jobs name.
TEST_F(CoordinatorTest, AStartRemovesResultFilesThatNoJobNames) {
  const std::filesystem::path results = scratch_ / "data" / "results";
  {
    auto coordinator = open();
    submit(*coordinator, 1);
    const Claim claimed = claim(*coordinator);
    std::ofstream(results / "kept.h5") << "result";
    value_of(coordinator->with_store([&](JobStore& store, Timestamp now) {
      return store.complete(claimed.job.id, claimed.token, "results/kept.h5", "{}", now);
    }));
  }
  std::ofstream(results / "orphan.h5") << "result";
  std::ofstream(results / "cut-off.h5.partial") << "res";
  auto coordinator = open();
  EXPECT_TRUE(std::filesystem::exists(results / "kept.h5"));
  EXPECT_FALSE(std::filesystem::exists(results / "orphan.h5"));
  EXPECT_FALSE(std::filesystem::exists(results / "cut-off.h5.partial"));
}

// A crash in a delete after the rows' commit and before the files' removal: the files that the erased
// rows named are no job's, and the next start removes them; a file that a remaining job names stays.
TEST_F(CoordinatorTest, AStartRemovesTheFilesOfADeleteThatACrashCutShort) {
  const std::filesystem::path data = scratch_ / "data";
  JobId kept;
  {
    auto coordinator = open();
    const auto run = [&](int n) {
      submit(*coordinator, n);
      const Claim claimed = claim(*coordinator);
      const std::string path = "results/" + std::to_string(n) + ".h5";
      std::ofstream(data / path) << "result";
      return value_of(coordinator->with_store([&](JobStore& store, Timestamp now) {
               return store.complete(claimed.job.id, claimed.token, path, "{}", now);
             })).id;
    };
    const JobId erased = run(1);
    kept = run(2);
    const Erased rows = value_of(coordinator->with_store([&](JobStore& store, Timestamp now) {
      return store.erase(erased, false, now);
    }));
    EXPECT_EQ(rows.files, std::vector<std::string>{"results/1.h5"});  // left in place: the crash
  }
  auto coordinator = open();
  EXPECT_FALSE(std::filesystem::exists(data / "results" / "1.h5"));
  EXPECT_TRUE(std::filesystem::exists(data / "results" / "2.h5"));
  EXPECT_EQ(state(*coordinator, kept), JobState::succeeded);
}

}  // namespace
}  // namespace pipeflow::server
