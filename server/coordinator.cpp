#include "coordinator.h"

#include <iostream>

namespace pipeflow::server {

Result<std::unique_ptr<Coordinator>> Coordinator::open(const CoordinatorOptions& options) {
  std::error_code error;
  std::filesystem::create_directories(options.data_dir / "results", error);
  if (error) {
    return Status(StatusCode::failed_precondition,
                  "cannot create " + (options.data_dir / "results").string() + ": " + error.message());
  }
  PIPEFLOW_ASSIGN_OR_RETURN(auto store, JobStore::open(options.data_dir / "pipeflow.db", options.store));
  return std::unique_ptr<Coordinator>(new Coordinator(std::move(store), options));
}

Coordinator::Coordinator(JobStore store, const CoordinatorOptions& options)
    : options_(options), results_dir_(options.data_dir / "results"), store_(std::move(store)) {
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
}

Timestamp Coordinator::now() {
  return std::chrono::time_point_cast<std::chrono::milliseconds>(std::chrono::system_clock::now());
}

Result<std::optional<Claim>> Coordinator::claim(const std::string& worker_id,
                                                std::chrono::system_clock::time_point until,
                                                const std::function<bool()>& cancelled) {
  std::unique_lock lock(mutex_);
  for (;;) {
    if (stopping_ || cancelled()) return std::optional<Claim>();
    auto claimed = store_.claim(worker_id, options_.lease, now());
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
  }
}

}  // namespace pipeflow::server
