#include "coordinator.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <iostream>
#include <set>

namespace pipeflow::server {

Result<std::unique_ptr<Coordinator>> Coordinator::open(const CoordinatorOptions& options) {
  std::error_code error;
  const std::filesystem::path results = options.data_dir / "results";
  const std::filesystem::path checkpoints = options.data_dir / "checkpoints";
  for (const std::filesystem::path& dir : {results, checkpoints}) {
    std::filesystem::create_directories(dir, error);
    if (error) return Status(StatusCode::failed_precondition, "cannot create " + dir.string() + ": " + error.message());
  }
  // One server per data directory: the lock is the kernel's, so it goes with the process however it ends.
  const std::filesystem::path lock_path = options.data_dir / "server.lock";
  const int lock = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock < 0 || ::flock(lock, LOCK_EX | LOCK_NB) != 0) {
    if (lock >= 0) ::close(lock);
    return Status(StatusCode::failed_precondition,
                  options.data_dir.string() + " is in use by another pipeflow-server (" + lock_path.string() + ")");
  }
  // Uploads cut off by a crash: never committed, so nothing refers to them.
  for (const auto& entry : std::filesystem::directory_iterator(results, error))
    if (entry.path().extension() == ".partial") std::filesystem::remove(entry.path(), error);
  auto store = JobStore::open(options.data_dir / "pipeflow.db", options.store);
  if (!store.ok()) {
    ::close(lock);
    return store.status();
  }
  // Checkpoints that no job names: cut off, replaced or of a job that finished before a crash.
  const auto kept = store->checkpoint_paths();
  if (kept.ok()) {
    const std::set<std::string> named(kept->begin(), kept->end());
    for (const auto& entry : std::filesystem::directory_iterator(checkpoints, error))
      if (!named.contains("checkpoints/" + entry.path().filename().string())) std::filesystem::remove(entry.path(), error);
  }
  return std::unique_ptr<Coordinator>(new Coordinator(std::move(store).value(), options, lock));
}

Coordinator::Coordinator(JobStore store, const CoordinatorOptions& options, int lock)
    : options_(options), lock_(lock), store_(std::move(store)), live_(options.live_rows) {
  maintenance_ = std::thread([this] { maintain(); });
}

Coordinator::~Coordinator() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  stop_.notify_all();
  queued_.notify_all();
  maintenance_.join();
  ::close(lock_);
}

Timestamp Coordinator::now() {
  return std::chrono::time_point_cast<std::chrono::milliseconds>(std::chrono::system_clock::now());
}

Result<std::optional<Claim>> Coordinator::claim(const std::string& worker_id, const std::string& code_version,
                                                std::chrono::system_clock::time_point until,
                                                const std::function<bool()>& cancelled) {
  std::unique_lock lock(mutex_);
  for (;;) {
    if (stopping_ || cancelled()) return std::optional<Claim>();
    auto claimed = store_.claim(worker_id, code_version, options_.lease, now());
    if (!claimed.ok() || claimed->has_value() || std::chrono::system_clock::now() >= until) {
      if (claimed.ok() && claimed->has_value()) live_.start_attempt((*claimed)->job.id);
      return claimed;
    }
    // A requeued job (lost lease) comes without a notification: look again every second.
    queued_.wait_until(lock, std::min(until, std::chrono::system_clock::now() + std::chrono::seconds(1)));
  }
}

void Coordinator::maintain() {
  std::unique_lock lock(mutex_);
  while (!stop_.wait_for(lock, std::chrono::seconds(1), [this] { return stopping_; })) {
    const auto requeued = store_.requeue_expired(now());
    if (!requeued.ok()) {
      std::cerr << "pipeflow-server: requeueing lost jobs failed: " << requeued.status().message() << '\n';
      continue;
    }
    for (const JobId job : *requeued)
      std::cerr << "pipeflow-server: " << to_string(job) << " requeued: its worker stopped heartbeating\n";
    if (!requeued->empty()) queued_.notify_all();
    // A finished job needs its checkpoint no more.
    if (const auto done = store_.take_finished_checkpoints(); done.ok()) {
      std::error_code ignored;
      for (const std::string& path : *done) std::filesystem::remove(options_.data_dir / path, ignored);
    }
  }
}

}  // namespace pipeflow::server
