#pragma once
// The summary of one run, printed for people or as JSON (--json) for scripts.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "scene/derived_values.h"

namespace pipeflow::worker {

// Axial quantities are downward positive, as in dem::FlowSample.
struct RunSummary {
  std::int64_t particles = 0;
  std::int64_t steps = 0;
  double simulated_time = 0;  // s
  double wall_time = 0;       // s
  double particle_steps_per_second = 0;
  // Samples after the settle time, behind the means below (which are null in JSON without samples).
  std::int64_t samples = 0;
  double settle_time = 0;          // s
  double mean_axial_velocity = 0;  // m/s
  double mass_flux = 0;            // kg/s, Q = N m <v_z> / L
  double mass_flux_z0 = 0;         // kg/s, <mdot_0>
  double mass_flux_z0_sigma = 0;   // kg/s, standard deviation of mdot_0
  bool jammed = false;
  std::optional<double> jam_time;  // s
  bool stopped_early = false;      // an observer ended the run (a jam)
  std::vector<std::string> effects;
  std::vector<std::string> startup_effects;
  double timestep = 0;  // s
  std::string timestep_rule;
  std::int64_t neighbor_rebuilds = 0;
  std::vector<scene::DerivedValue> derived;
  std::string output;       // the HDF5 file
  std::string saved_state;  // "" unless --save-state
};

std::string to_json(const RunSummary& summary);
std::string to_text(const RunSummary& summary);

}  // namespace pipeflow::worker
