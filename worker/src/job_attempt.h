#pragma once
// One attempt at a job the server assigned: the run on this machine (from the job's checkpoint when it
// has one), with a reporter thread that heartbeats (renewing the lease, learning of cancellation),
// streams progress and the t x z field rows and uploads periodic checkpoints, and at the end the upload
// of the summary or failure with the HDF5 file. Stopped by a signal, the attempt checkpoints at the next
// pause point, uploads the checkpoint and hands the job back (Release).
#include <spdlog/spdlog.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <mutex>
#include <optional>
#include <vector>

#include "local_run.h"
#include "pipeflow/v1/service.pb.h"
#include "service_connection.h"

namespace pipeflow::worker {

class JobAttempt : public RunMonitor, public RunPauses {
 public:
  // checkpoint_interval: wall time between periodic checkpoints (0: only when stopped by a signal);
  // threads: the core's for the run.
  JobAttempt(ServiceConnection& connection, v1::Assignment assignment, std::filesystem::path work_dir,
             std::chrono::seconds checkpoint_interval, int threads);
  // Runs the job and uploads its outcome, or hands it back when a stop signal came (returns false);
  // never throws (what goes wrong is the job's failure or logged).
  bool execute();

  bool on_sample(std::uint64_t index, const dem::FlowSample& sample, const dem::FlowStatistics& statistics) override;
  Action at_pause_point(const dem::Simulation& sim) override;
  void checkpoint_written(const dem::Simulation& sim, const Written& written) override;

 private:
  enum class Stop { none, cancelled, abandoned };
  struct Files {
    std::filesystem::path output, resume, checkpoint;
  };

  // false when the run was stopped by a signal and the job handed back.
  bool run_and_upload(const Files& files);
  // The job's checkpoint from the server into `file`, or nothing (none, or it did not come whole).
  bool fetch_checkpoint(const std::filesystem::path& file);
  // Streams a checkpoint file; true once the server holds it.
  bool upload_checkpoint(const v1::CheckpointEnd& end, std::chrono::milliseconds timeout);
  void release(const std::string& reason);
  void report_until_done();
  void heartbeat();
  void send_rows();
  // The oldest `most` rows not yet taken.
  std::vector<v1::FieldRow> unsent_rows(std::size_t most);
  // The server has taken every sample below `next`: the rows below it go.
  void rows_taken(std::uint64_t next);
  // Streams the outcome and the file, trying again while the server is unreachable.
  void upload_outcome(const v1::UploadEnd& end, const std::filesystem::path* file);
  // A line of the worker's log about this job: "JOB: line".
  void log(spdlog::level::level_enum level, const std::string& line);

  ServiceConnection& connection_;
  const v1::Assignment assignment_;
  const std::filesystem::path work_dir_;

  std::mutex mutex_;  // guards what the run thread and the reporter share
  std::condition_variable wake_reporter_;
  bool done_ = false;      // the attempt is over: the reporter stops
  bool run_over_ = false;  // the run is over: no more rows on their own, the outcome carries the rest
  v1::Progress progress_;
  // The rows not yet taken by the server, oldest first, all from rows_acknowledged_ on (rows_taken()
  // drops those below it, on_sample() adds none); the run file holds every row. At most
  // kMaxUnsentRowBytes: while the server is unreachable the oldest go (it then skips them).
  std::deque<v1::FieldRow> rows_;
  std::size_t row_bytes_ = 0;
  std::uint64_t rows_acknowledged_ = 0;  // the server has taken every sample below this
  bool rows_dropped_ = false;            // logged once
  const std::chrono::seconds checkpoint_interval_;
  const int threads_;
  std::chrono::steady_clock::time_point next_checkpoint_;
  Action last_action_ = Action::go_on;
  std::filesystem::path checkpoint_file_;
  std::optional<v1::CheckpointEnd> checkpoint_to_upload_;  // a periodic checkpoint for the reporter
  std::optional<v1::CheckpointEnd> final_checkpoint_;      // the one of a stop, which the run thread sends
  std::atomic<Stop> stop_{Stop::none};
  std::int64_t total_steps_ = 0;
  std::int64_t particles_ = 0;
  std::chrono::steady_clock::time_point last_sample_wall_;
  std::int64_t last_sample_step_ = 0;
};

}  // namespace pipeflow::worker
