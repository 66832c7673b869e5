#pragma once
// A compiled kernel: the force evaluation and the time step for one combination of effects, behind
// one virtual call per advance(), so that no contact branches on the effects. Internal to the core.
#include <cstdint>
#include <memory>

#include "dem/simulation.h"
#include "dem/simulation_state.h"

namespace pipeflow::dem {

class Kernel {
 public:
  virtual ~Kernel() = default;
  // Forces and torques at the current positions; history_dt advances the tangential springs (0 for a
  // re-evaluation that must not count as a step).
  virtual void compute_forces(SimulationState& s, double history_dt) const = 0;
  virtual void advance(SimulationState& s, std::int64_t steps) const = 0;
  // Applies the pending half kick to the state itself (before the forces change for another reason).
  virtual void synchronise(SimulationState& s) const = 0;
  // The velocities at the current step into s.v_synchronised and s.w_synchronised.
  virtual void synchronised_velocities(const SimulationState& s) const = 0;
  // The elastic energy of the contacts at the current positions, by the kernel's normal law.
  virtual double elastic_energy(const SimulationState& s) const = 0;
};

// The kernel compiled for these effects.
std::unique_ptr<Kernel> make_kernel(const Effects& effects);

}  // namespace pipeflow::dem
