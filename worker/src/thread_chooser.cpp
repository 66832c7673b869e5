#include "thread_chooser.h"

#include <algorithm>

namespace pipeflow::worker {

ThreadChooser::ThreadChooser(int team, double window, double retry)
    : window_(window), retry_(retry), since_trials_(retry) {
  for (int size = std::max(team, 1); size > 1; size /= 2) sizes_.push_back(size);
  sizes_.push_back(1);
  rate_.assign(sizes_.size(), 0);
}

void ThreadChooser::ran(double work, double seconds) {
  if (sizes_.size() == 1) return;
  window_work_ += work;
  window_seconds_ += seconds;
  since_trials_ += seconds;
  if (window_seconds_ < window_) return;
  rate_[current_] = window_work_ / window_seconds_;
  window_work_ = window_seconds_ = 0;
  if (!trying_) {
    if (since_trials_ < retry_) return;
    trying_ = true;
    chosen_ = current_;
    current_ = next_trial(0);
    return;
  }
  const std::size_t next = next_trial(current_ + 1);
  if (next < sizes_.size()) {
    current_ = next;
    return;
  }
  // Every rate is of a window of this round or the one just before it; of equal ones the larger team.
  trying_ = false;
  since_trials_ = 0;
  current_ = static_cast<std::size_t>(std::max_element(rate_.begin(), rate_.end()) - rate_.begin());
}

}  // namespace pipeflow::worker
