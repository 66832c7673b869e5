#include "thread_chooser.h"

#include <algorithm>

namespace pipeflow::worker {

ThreadChooser::ThreadChooser(int team, double window, double retry)
    : team_(std::max(team, 1)), window_(window), retry_(retry), current_(team_), since_trial_(retry) {}

void ThreadChooser::ran(double work, double seconds) {
  if (team_ == 1) return;
  window_work_ += work;
  window_seconds_ += seconds;
  since_trial_ += seconds;
  if (window_seconds_ < window_) return;
  rate_of(current_) = window_work_ / window_seconds_;
  window_work_ = window_seconds_ = 0;
  if (trial_) {
    // Both rates are of neighbouring windows; of equal ones the team goes on.
    trial_ = false;
    since_trial_ = 0;
    current_ = rate_one_ > rate_team_ ? 1 : team_;
  } else if (since_trial_ >= retry_) {
    trial_ = true;
    current_ = other();
  }
}

}  // namespace pipeflow::worker
