#pragma once
// What the workers stream about their running jobs, held in memory: the latest progress and the rows of
// the t x z fields. It is a view, not a record: the stored result is the job's HDF5 file.
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <vector>

#include "job_store.h"
#include "pipeflow/v1/service.pb.h"

namespace pipeflow::server {

class LiveView {
 public:
  // A new attempt begins. The rows stay: a job's trajectory is the same in every attempt, so an attempt
  // from the start resends rows already held (ignored) and one resumed from a checkpoint goes on after
  // them. When the view lacks rows before a resumed attempt's first (the server restarted since), that
  // attempt's rows are not held.
  void start_attempt(JobId job);
  void set_progress(JobId job, const v1::Progress& progress);
  // Stores the row if it is the next one (sample = rows stored); a resent row is ignored. Returns the
  // rows stored, so that the worker knows where to resume.
  std::uint64_t add_row(JobId job, const v1::FieldRow& row);
  // The job is finished. Its rows stay for the watchers still reading them, until kKeptFinished jobs
  // have finished after it; its last progress stays for display.
  void finish(JobId job);
  static constexpr std::size_t kKeptFinished = 64;

  std::optional<v1::Progress> progress(JobId job) const;
  // Rows from index `first` on.
  std::vector<v1::FieldRow> rows_from(JobId job, std::uint64_t first) const;

 private:
  struct Entry {
    v1::Progress progress;
    std::vector<v1::FieldRow> rows;
  };
  mutable std::mutex mutex_;
  std::map<JobId, Entry> jobs_;
  std::deque<JobId> finished_;  // oldest first, those whose rows are still held
};

}  // namespace pipeflow::server
