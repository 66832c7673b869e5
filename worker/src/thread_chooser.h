#pragma once
// How many of a run's threads its next steps go on: the whole team, or a smaller one down to one
// thread, by the rates each reached when it last ran. A team waits for its slowest thread twice a step,
// so where other work holds some of the machine's cores a smaller team, or one thread, can be many times
// faster than the whole one (README Threads); the trajectory is the same to the bit for any number of
// threads, so the choice may change between any two blocks of steps.
#include <cstddef>
#include <vector>

namespace pipeflow::worker {

class ThreadChooser {
 public:
  // team: the run's threads. The sizes tried are the team and its halvings down to one thread (8, 4, 2,
  // 1; 6, 3, 1). The team runs first; after its first window each other size runs one window in turn,
  // and so again every `retry` seconds: the fastest goes on. Seconds are the core's wall time.
  explicit ThreadChooser(int team, double window = 0.25, double retry = 60.0);

  int team() const { return sizes_.front(); }
  // For the next block of steps.
  int threads() const { return sizes_[current_]; }
  // After a block: `work` particle-steps run on threads() in `seconds`.
  void ran(double work, double seconds);

 private:
  // The first size from `from` on that a round of trials has not run: not the one it started from.
  std::size_t next_trial(std::size_t from) const { return from == chosen_ ? from + 1 : from; }

  std::vector<int> sizes_;    // largest first
  std::vector<double> rate_;  // particle-steps/s of each size when it last ran a window
  double window_, retry_;
  std::size_t current_ = 0;
  std::size_t chosen_ = 0;  // the size a round of trials started from
  bool trying_ = false;     // a round of trials is running
  double window_work_ = 0, window_seconds_ = 0;
  double since_trials_;  // s since the last round of trials ended
};

}  // namespace pipeflow::worker
