// The time loop: the startup, the switch of wall, and the observers at their intervals.
#include "dem/simulation.h"

#include <algorithm>

namespace pipeflow::dem {

RunOutcome run(Simulation& sim, const std::vector<Observer*>& observers, const RunControl& control) {
  const Derived& d = sim.derived();
  RunOutcome outcome;
  auto observe_all = [&](bool due_only) {
    for (Observer* o : observers) {
      const std::int64_t every = o->interval();
      if (every <= 0 || (due_only && sim.step() % every != 0)) continue;
      if (!o->observe(sim)) outcome.stopped_by_observer = true;
    }
  };
  for (Observer* o : observers) o->start(sim);
  if (!control.resumed) observe_all(false);
  while (sim.step() < d.total_steps && !outcome.stopped_by_observer) {
    std::int64_t next = d.total_steps;
    if (sim.step() < d.startup_steps) next = std::min(next, d.startup_steps);
    if (control.pause_every > 0) next = std::min(next, (sim.step() / control.pause_every + 1) * control.pause_every);
    for (const Observer* o : observers)
      if (o->interval() > 0) next = std::min(next, (sim.step() / o->interval() + 1) * o->interval());
    sim.advance(next - sim.step());
    if (sim.step() == d.startup_steps && d.startup_steps > 0) sim.set_wall(d.wall);
    observe_all(true);
    if (control.at_pause_point && !outcome.stopped_by_observer && !control.at_pause_point(sim)) {
      outcome.paused = true;
      return outcome;
    }
  }
  // The last state, when it fell between two intervals.
  if (!outcome.stopped_by_observer)
    for (Observer* o : observers)
      if (o->interval() > 0 && sim.step() % o->interval() != 0 && !o->observe(sim)) outcome.stopped_by_observer = true;
  for (Observer* o : observers) o->finish(sim);
  return outcome;
}

}  // namespace pipeflow::dem
