#include "coordinator.h"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <set>

namespace pipeflow::server {
namespace {

Timestamp wall_time(std::chrono::system_clock::time_point time) {
  return std::chrono::time_point_cast<std::chrono::milliseconds>(time);
}

// A path the server must write to, refused as read-only (a read-only mount, or a mode without write
// permission) before anything tries to write there; a path that does not exist yet is not refused.
Status require_writable(const std::filesystem::path& path, const std::string& what) {
  if (::access(path.c_str(), W_OK) == 0 || errno == ENOENT) return Status();
  return Status(StatusCode::failed_precondition,
                path.string() + " is read-only (" + std::strerror(errno) + "); the server writes " + what + " there");
}

// Removes the files of `dir` (a directory of the data directory) whose paths, as the store keeps them
// ("results/NAME"), are not among `named`; removes nothing when the store could not say.
void remove_unnamed_files(const std::filesystem::path& dir, const Result<std::vector<std::string>>& named) {
  if (!named.ok()) {
    spdlog::warn("{} is not cleaned: {}", dir.string(), named.status().message());
    return;
  }
  const std::set<std::string> kept(named->begin(), named->end());
  std::error_code error;
  int removed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
    if (kept.contains(dir.filename().string() + "/" + entry.path().filename().string())) continue;
    removed += std::filesystem::remove(entry.path(), error) ? 1 : 0;
  }
  if (removed > 0)
    spdlog::info("removed {} file(s) of {} that no job names", removed, dir.string());
}

}  // namespace

Result<std::unique_ptr<Coordinator>> Coordinator::open(const CoordinatorOptions& options) {
  PIPEFLOW_RETURN_IF_ERROR(require_writable(options.data_dir, "its database, results and checkpoints"));
  const std::filesystem::path database = options.data_dir / "pipeflow.db";
  PIPEFLOW_RETURN_IF_ERROR(require_writable(database, "the queue"));
  std::error_code error;
  const std::filesystem::path results = options.data_dir / "results";
  const std::filesystem::path checkpoints = options.data_dir / "checkpoints";
  for (const std::filesystem::path& dir : {results, checkpoints}) {
    std::filesystem::create_directories(dir, error);
    if (error) return Status(StatusCode::failed_precondition, "cannot create " + dir.string() + ": " + error.message());
  }
  // The data directory is its owner's alone, also one made before with a wider mode.
  for (const std::filesystem::path& dir : {options.data_dir, results, checkpoints}) {
    std::filesystem::permissions(dir, std::filesystem::perms::owner_all, error);
    if (error) return Status(StatusCode::failed_precondition, "cannot make " + dir.string() + " 0700: " + error.message());
  }
  // One server per data directory: the lock is the kernel's, so it goes with the process however it ends.
  const std::filesystem::path lock_path = options.data_dir / "server.lock";
  const int lock = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock < 0 || ::flock(lock, LOCK_EX | LOCK_NB) != 0) {
    if (lock >= 0) ::close(lock);
    return Status(StatusCode::failed_precondition,
                  options.data_dir.string() + " is in use by another pipeflow-server (" + lock_path.string() + ")");
  }
  auto store = JobStore::open(database, options.store);
  if (!store.ok()) {
    ::close(lock);
    return store.status();
  }
  // Files that no job names: uploads cut off by a crash (.partial), results renamed into place by an
  // upload that a crash stopped before its row was committed, checkpoints cut off, replaced or of a job
  // that finished before a crash. Nothing uploads yet, so none of them is about to be named.
  remove_unnamed_files(results, store->result_paths());
  remove_unnamed_files(checkpoints, store->checkpoint_paths());
  if (const Status renewed = store->renew_running_leases(wall_time(options.wall_clock())); !renewed.ok()) {
    ::close(lock);
    return renewed;
  }
  return std::unique_ptr<Coordinator>(new Coordinator(std::move(store).value(), options, lock));
}

Coordinator::Coordinator(JobStore store, const CoordinatorOptions& options, int lock)
    : options_(options),
      started_wall_(options.wall_clock()),
      started_steady_(options.steady_clock()),
      lock_(lock),
      store_(std::move(store)),
      live_(options.live_rows) {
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

Timestamp Coordinator::now() const {
  return wall_time(started_wall_ + std::chrono::duration_cast<std::chrono::system_clock::duration>(
                                       options_.steady_clock() - started_steady_));
}

Result<std::optional<Claim>> Coordinator::claim(const std::string& worker_id, const std::string& code_version,
                                                std::chrono::steady_clock::time_point until,
                                                const std::function<bool()>& cancelled) {
  std::unique_lock lock(mutex_);
  for (;;) {
    if (stopping_ || cancelled()) return std::optional<Claim>();
    auto claimed = store_.claim(worker_id, code_version, options_.lease, now());
    if (!claimed.ok() || claimed->has_value() || std::chrono::steady_clock::now() >= until) {
      if (claimed.ok() && claimed->has_value()) live_.start_attempt((*claimed)->job.id);
      return claimed;
    }
    // A requeued job (lost lease) comes without a notification: look again every second.
    queued_.wait_until(lock, std::min(until, std::chrono::steady_clock::now() + std::chrono::seconds(1)));
  }
}

Result<LostWorkers> Coordinator::requeue_lost() {
  std::lock_guard lock(mutex_);
  return requeue_lost_locked();
}

Result<LostWorkers> Coordinator::requeue_lost_locked() {
  auto lost = store_.requeue_expired(now());
  if (!lost.ok()) {
    spdlog::error("requeueing lost jobs failed: {}", lost.status().message());
    return lost;
  }
  for (const JobId job : lost->requeued)
    spdlog::warn("{} requeued: its worker stopped heartbeating", to_string(job));
  for (const JobId job : lost->failed) {
    spdlog::error("{} failed: its workers stopped heartbeating {} times", to_string(job), store_.max_lost_workers());
    live_.finish(job);
  }
  if (!lost->requeued.empty()) queued_.notify_all();
  return lost;
}

void Coordinator::maintain() {
  std::unique_lock lock(mutex_);
  while (!stop_.wait_for(lock, std::chrono::seconds(1), [this] { return stopping_; })) {
    (void)requeue_lost_locked();
    // A finished job needs its checkpoint no more.
    if (const auto done = store_.take_finished_checkpoints(); done.ok()) {
      std::error_code ignored;
      for (const std::string& path : *done) std::filesystem::remove(options_.data_dir / path, ignored);
    }
  }
}

}  // namespace pipeflow::server
