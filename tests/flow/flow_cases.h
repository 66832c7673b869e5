#pragma once
// The `flow` tier's cases: short pipes of the paper's material and protocol whose flow moves when the
// physics moves (friction, restitution, the helix's beads), each with the one value it compares against
// the references that test_flow_tier.cpp stores. flow_tier_reference runs them over seeds to make those.
#include <cstdint>
#include <vector>

#include "support/flow_run.h"

namespace pipeflow::testing {

struct FlowCase {
  const char* name;        // the test's name
  const char* observable;  // what value() returns, with its unit
  dem::SceneSpec (*scene)(std::uint64_t seed);
  double settle_time;      // s: statistics from here on
  double (*value)(const FlowResult&);
};

inline double flux(const FlowResult& r) { return r.mass_flux; }
inline double axial_velocity(const FlowResult& r) { return r.mean_axial_velocity; }

// 0.1 m pipes: a tenth of the paper's particles, so seconds of CPU per simulated second.
inline const std::vector<FlowCase>& flow_cases() {
  static const std::vector<FlowCase> cases{
      // Df 3.5, Vf 0.15 (230 spheres), smooth wall after a 0.3 s helix: the packing falls freely until it
      // plugs (about 0.75 s in this pipe), then flows at Q0.
      {"SmoothDf35Flux", "Q [kg/s]",
       [](std::uint64_t seed) { return with_startup_helix(paper_scene(3.5, 0.15, 3.0, 0.1, seed)); }, 1.2, flux},
      // Df 3.5 with the paper's 25 mm helix (Fig. 10): a steady flow from about 0.5 s on.
      {"HelixDf35AxialVelocity", "<v_z> [m/s]",
       [](std::uint64_t seed) { return with_helix(paper_scene(3.5, 0.15, 1.5, 0.1, seed)); }, 0.6, axial_velocity},
      // Df 2.5, Vf 0.175 (137 spheres) with the helix (Fig. 5): the narrow pipe that jams without it.
      {"HelixDf25AxialVelocity", "<v_z> [m/s]",
       [](std::uint64_t seed) { return with_helix(paper_scene(2.5, 0.175, 2.0, 0.1, seed)); }, 0.5, axial_velocity},
  };
  return cases;
}

}  // namespace pipeflow::testing
