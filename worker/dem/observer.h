#pragma once
// Observers on the time loop: the loop calls them every `interval` steps and does no I/O itself.
#include <cstdint>

namespace pipeflow::dem {

class Simulation;

class Observer {
 public:
  virtual ~Observer() = default;
  // Steps between calls to observe(), which also comes at the start and for the last state; 0: never
  // (start() and finish() still come).
  virtual std::int64_t interval() const = 0;
  virtual void start(const Simulation&) {}
  // Returns false to stop the run (for example once jammed).
  virtual bool observe(const Simulation& sim) = 0;
  virtual void finish(const Simulation&) {}
};

}  // namespace pipeflow::dem
