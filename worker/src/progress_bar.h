#pragma once
// A progress bar on the time loop: percent, simulated time, particle-steps per second and the time
// left. On a terminal it is redrawn in place; otherwise (a log file) one line per tenth of the run.
#include <chrono>
#include <cstdint>
#include <ostream>

#include "dem/observer.h"
#include "dem/simulation.h"

namespace pipeflow::worker {

class ProgressBar : public dem::Observer {
 public:
  ProgressBar(std::ostream& out, bool interactive, const dem::Simulation& sim);
  std::int64_t interval() const override { return interval_; }
  void start(const dem::Simulation& sim) override;
  bool observe(const dem::Simulation& sim) override;
  void finish(const dem::Simulation& sim) override;

 private:
  void draw(const dem::Simulation& sim);

  std::ostream& out_;
  bool interactive_;
  std::int64_t interval_;
  std::chrono::steady_clock::time_point started_, last_drawn_;
  std::int64_t first_step_ = 0;
  std::int64_t last_drawn_step_ = -1;
  int tenths_shown_ = -1;
};

}  // namespace pipeflow::worker
