#pragma once
// The server's state behind both services: the job store (one connection, used by one caller at a
// time), the directories of result files and checkpoints, the live view of running jobs, and the wake-up
// of workers waiting for a job. A maintenance thread requeues the jobs of workers that stopped
// heartbeating and removes the checkpoints of finished jobs.
//
// Its time (now()) is the wall clock at its start plus the steady clock's time since: leases and the
// order of events follow a monotonic clock, so that setting the system clock while it runs neither
// requeues a healthy job nor keeps a lost worker's job running; what it stores reads as wall time.
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "job_store.h"
#include "live_view.h"
#include "pipeflow/v1/limits.h"

namespace pipeflow::server {

struct CoordinatorOptions {
  std::filesystem::path data_dir;  // holds pipeflow.db, results/ and checkpoints/
  JobStore::Options store;
  std::chrono::seconds lease{20};  // of an attempt; workers heartbeat every quarter of it
  std::string code_version;        // the server's code identity, under which it queues new jobs
  // The clocks now() is made of (tests set them).
  std::function<std::chrono::system_clock::time_point()> wall_clock = std::chrono::system_clock::now;
  std::function<std::chrono::steady_clock::time_point()> steady_clock = std::chrono::steady_clock::now;
  LiveRowLimits live_rows;         // the memory the field rows of the live view may take
  std::uint64_t max_result_bytes = v1::limits::kDefaultResultFileBytes;  // of a result or checkpoint file
};

class Coordinator {
 public:
  // Creates the data directory if needed, locks it (FAILED_PRECONDITION when another server holds it),
  // removes uploads a crash cut off and the result files and checkpoints no job names, opens the
  // database, gives the running jobs a full lease and starts the maintenance thread.
  static Result<std::unique_ptr<Coordinator>> open(const CoordinatorOptions& options);
  ~Coordinator();
  Coordinator(const Coordinator&) = delete;
  Coordinator& operator=(const Coordinator&) = delete;

  // Runs fn(JobStore&, Timestamp now) alone on the store.
  template <class F>
  auto with_store(F&& fn) {
    std::lock_guard lock(mutex_);
    return fn(store_, now());
  }
  // Wakes the workers waiting in claim(): a job was queued.
  void job_queued() { queued_.notify_all(); }
  // Leases the oldest queued job of code_version to worker_id, waiting for one until `until` or until
  // `cancelled()` (the caller went away, or the server is shutting down); empty when none came.
  Result<std::optional<Claim>> claim(const std::string& worker_id, const std::string& code_version,
                                     std::chrono::steady_clock::time_point until,
                                     const std::function<bool()>& cancelled);
  // Requeues (or fails) the jobs whose workers' leases lapsed by now(); the maintenance thread calls it
  // every second.
  Result<LostWorkers> requeue_lost();

  LiveView& live() { return live_; }
  const CoordinatorOptions& options() const { return options_; }
  std::filesystem::path results_dir() const { return options_.data_dir / "results"; }
  Timestamp now() const;

 private:
  Coordinator(JobStore store, const CoordinatorOptions& options, int lock);
  Result<LostWorkers> requeue_lost_locked();
  void maintain();

  CoordinatorOptions options_;
  std::chrono::system_clock::time_point started_wall_;  // now()'s origin
  std::chrono::steady_clock::time_point started_steady_;
  int lock_;  // flock on DIR/server.lock, held while the server runs
  std::mutex mutex_;
  JobStore store_;
  std::condition_variable queued_;
  LiveView live_;
  bool stopping_ = false;
  std::condition_variable stop_;
  std::thread maintenance_;
};

}  // namespace pipeflow::server
