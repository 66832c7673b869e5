#pragma once
// Whether a run's next steps go on its team of threads or on one thread, by the rates each reached when
// it last ran. A team waits for its slowest thread twice a step, so where other work holds the machine's
// cores one thread can be many times faster than the team (README Threads); the trajectory is the same
// to the bit for any number of threads, so the choice may change between any two blocks of steps.
namespace pipeflow::worker {

class ThreadChooser {
 public:
  // team: the run's threads. The team runs first; after its first window one thread runs one window,
  // and so on every `retry` seconds: the faster of the two goes on. Seconds are the core's wall time.
  explicit ThreadChooser(int team, double window = 0.25, double retry = 60.0);

  int team() const { return team_; }
  // For the next block of steps.
  int threads() const { return current_; }
  // After a block: `work` particle-steps run on threads() in `seconds`.
  void ran(double work, double seconds);

 private:
  double& rate_of(int threads) { return threads == 1 ? rate_one_ : rate_team_; }
  int other() const { return current_ == 1 ? team_ : 1; }

  int team_;
  double window_, retry_;
  int current_;
  double window_work_ = 0, window_seconds_ = 0;
  double since_trial_;                   // s since the choice not running was last tried
  bool trial_ = false;                   // the window running tries the other choice
  double rate_one_ = 0, rate_team_ = 0;  // particle-steps/s of each when it last ran a window
};

}  // namespace pipeflow::worker
