#pragma once
// What the workers stream about their running jobs, held in memory: the latest progress and a bounded
// window of the latest rows of the t x z fields. It is a view, not a record: every row is in the job's
// HDF5 file, which Watch reads for the rows the window no longer holds.
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <vector>

#include "job_store.h"
#include "pipeflow/v1/service.pb.h"

namespace pipeflow::server {

// The memory the rows may take, in bytes of their serialized messages (pipeflow-server
// --live-rows-per-job and --live-rows-total, in MiB). Beyond a job's bound its oldest rows go; beyond
// the total, the oldest rows of finished jobs, then those of the job adding a row.
struct LiveRowLimits {
  std::size_t bytes_per_job = std::size_t{16} << 20;
  std::size_t bytes_total = std::size_t{512} << 20;
};

class LiveView {
 public:
  explicit LiveView(LiveRowLimits limits = {});

  // A new attempt begins. The rows stay: a job's trajectory is the same in every attempt, so an attempt
  // from the start resends rows already taken (ignored) and one resumed from a checkpoint goes on after
  // them.
  void start_attempt(JobId job);
  void set_progress(JobId job, const v1::Progress& progress);
  // Takes the row if its sample is the next one expected or a later one (rows in between were lost: the
  // server restarted, or the worker dropped rows it could not send; the window starts again at it); a
  // resent row is ignored. Returns the next sample expected, so that the worker knows where to go on.
  std::uint64_t add_row(JobId job, const v1::FieldRow& row);
  // The job is finished. Its rows stay for the watchers still reading them, until kKeptFinished jobs
  // have finished after it or the total bound needs their room; its last progress stays for display.
  void finish(JobId job);
  static constexpr std::size_t kKeptFinished = 64;

  std::optional<v1::Progress> progress(JobId job) const;
  struct HeldRows {
    std::uint64_t first = 0;  // the sample of rows[0], or the next one expected when rows is empty
    std::vector<v1::FieldRow> rows;
  };
  // The rows held from sample `from` on; when first > from, those before first are not held.
  HeldRows rows_from(JobId job, std::uint64_t from) const;
  std::size_t bytes() const;  // of every row held
  const LiveRowLimits& limits() const { return limits_; }

 private:
  struct Entry {
    v1::Progress progress;
    std::deque<v1::FieldRow> rows;
    std::uint64_t next = 0;  // the sample expected next
    std::size_t bytes = 0;
  };
  void drop_oldest(Entry& entry);

  const LiveRowLimits limits_;
  mutable std::mutex mutex_;
  std::map<JobId, Entry> jobs_;
  std::deque<JobId> finished_;  // oldest first, those whose rows are still held
  std::size_t bytes_ = 0;
};

}  // namespace pipeflow::server
