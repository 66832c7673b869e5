#pragma once
// What `watch` knows and shows: the latest Job of every job watched, and its progress on stderr.
#include <chrono>
#include <optional>
#include <ostream>
#include <string>
#include <unordered_map>
#include <vector>

#include "pipeflow/v1/service.pb.h"

namespace pipeflow::client {

using WatchClock = std::chrono::steady_clock;

// A running job's progress as watch received it, and when.
struct ProgressSample {
  WatchClock::time_point at;
  double simulated_time = 0;  // s
  std::uint64_t step = 0;
};

// Wall-clock seconds until the run's last step, at the rate simulated time advanced from `first` to
// `latest` (the run's end in simulated time from the steps: a constant timestep); none before that rate
// is known. A run that jams stops sooner: the estimate is then an upper bound.
std::optional<double> seconds_left(const ProgressSample& first, const ProgressSample& latest,
                                   std::uint64_t total_steps);

// The latest Job of every job watched, in the order the server first sent them, and a sweep's counts.
class WatchedJobs {
 public:
  void apply(const v1::WatchEvent& event, WatchClock::time_point received = WatchClock::now());
  const std::vector<v1::Job>& jobs() const { return jobs_; }
  const std::optional<v1::SweepCounts>& counts() const { return counts_; }  // set when watching a sweep
  // A running job's time left (seconds_left from its first progress this attempt to its latest).
  std::optional<double> seconds_left(const v1::Job& job) const;

 private:
  void sample_progress(const v1::Job& job, WatchClock::time_point received);

  std::vector<v1::Job> jobs_;
  std::unordered_map<std::string, std::size_t> index_;  // id -> position in jobs_
  std::optional<v1::SweepCounts> counts_;
  // Running jobs: the first progress received of their current attempt, and the latest.
  std::unordered_map<std::string, std::pair<ProgressSample, ProgressSample>> progress_;
};

// Interactive (out is the terminal on stderr): redrawn in place, a sweep's counts and one line with a bar per
// running job. Otherwise (a log): a line for each job whose line changed, at most every few seconds.
class WatchDisplay {
 public:
  WatchDisplay(std::ostream& out, bool interactive, const WatchedJobs& watched);
  void update();                       // after each event
  void note(const std::string& line);  // a line that stays, above the redrawn ones
  void finish();                       // the last state, whatever the time since the last lines

 private:
  void redraw();
  void erase();
  void log_changes();

  std::ostream& out_;
  bool interactive_;
  const WatchedJobs& watched_;
  int lines_drawn_ = 0;  // terminal: the lines to redraw
  // Log: what was last printed, to print only changes, and when.
  std::string counts_logged_;
  std::unordered_map<std::string, std::string> lines_logged_;  // by job id
  std::optional<WatchClock::time_point> last_logged_;
};

}  // namespace pipeflow::client
