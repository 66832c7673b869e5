#pragma once
// One attempt at a job the server assigned: the run on this machine, with a reporter thread that
// heartbeats (renewing the lease, learning of cancellation) and streams progress and the t x z field
// rows, and at the end the upload of the summary or failure with the HDF5 file.
#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <ostream>
#include <vector>

#include "local_run.h"
#include "pipeflow/v1/service.pb.h"
#include "service_connection.h"

namespace pipeflow::worker {

class JobAttempt : public RunMonitor {
 public:
  JobAttempt(ServiceConnection& connection, v1::Assignment assignment, std::filesystem::path work_dir,
             std::ostream& log);
  // Runs the job and uploads its outcome; never throws (what goes wrong is the job's failure or logged).
  void execute();

  bool on_sample(std::uint64_t index, const dem::FlowSample& sample, const dem::FlowStatistics& statistics) override;

 private:
  enum class Stop { none, cancelled, abandoned };

  void run_and_upload(const std::filesystem::path& output);
  void report_until_done();
  void heartbeat();
  void send_rows();
  // Streams the outcome and the file, trying again while the server is unreachable.
  void upload_outcome(const v1::UploadEnd& end, const std::filesystem::path* file);
  void log(const std::string& line);

  ServiceConnection& connection_;
  const v1::Assignment assignment_;
  const std::filesystem::path work_dir_;
  std::ostream& log_;

  std::mutex mutex_;  // guards what the run thread and the reporter share
  std::condition_variable wake_reporter_;
  bool done_ = false;      // the attempt is over: the reporter stops
  bool run_over_ = false;  // the run is over: no more rows on their own, the outcome carries the rest
  v1::Progress progress_;
  std::vector<v1::FieldRow> rows_;  // all rows: after a server restart it asks for them again
  std::uint64_t rows_acknowledged_ = 0;
  std::atomic<Stop> stop_{Stop::none};
  std::int64_t total_steps_ = 0;
  std::int64_t particles_ = 0;
  std::chrono::steady_clock::time_point last_sample_wall_;
  std::int64_t last_sample_step_ = 0;
};

}  // namespace pipeflow::worker
