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

// The latest Job of every job watched, in the order the server first sent them, and a sweep's counts.
class WatchedJobs {
 public:
  void apply(const v1::WatchEvent& event);
  const std::vector<v1::Job>& jobs() const { return jobs_; }
  const std::optional<v1::SweepCounts>& counts() const { return counts_; }  // set when watching a sweep

 private:
  std::vector<v1::Job> jobs_;
  std::unordered_map<std::string, std::size_t> index_;  // id -> position in jobs_
  std::optional<v1::SweepCounts> counts_;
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
  std::optional<std::chrono::steady_clock::time_point> last_logged_;
};

}  // namespace pipeflow::client
