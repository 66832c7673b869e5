// The `flow` tier: short flows of the paper's material against references measured over seeds, so that a
// change that moves the flux or the helix effect fails here and not only in the long tier (0.1 m pipes do
// not jam, so jamming is left to the long tier).
//
// The flow is chaotic: any change of a trajectory, even a rounding-level one, gives another sample of the
// same statistics. So a test compares its seed's value x with the mean m and standard deviation s over
// M seeds stored below and fails when |x - m| > 4 s sqrt(1 + 1/M): four standard deviations of the
// difference of one run and an M-run mean. With s itself from M = 8 runs (Student's t, 7 degrees of
// freedom), a change that moves trajectories but not the physics still fails a given case about 5 times
// in 1000. Regenerate the table after a change that is meant to move the physics (about 10 minutes of
// one core for 8 seeds):
//
//   cmake --build build --target flow_tier_reference && build/tests/flow/flow_tier_reference 8
#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <stdexcept>
#include <string>

#include "flow/flow_cases.h"

namespace pipeflow::testing {
namespace {

struct Reference {
  const char* name;
  double mean;
  double standard_deviation;
  int seeds;
};

// Measured 2026-12-17 with the command above (seeds 1-8). Tolerances: 14.7 %, 1.7 % and 5.7 %.
const Reference kReferences[] = {
    {"SmoothDf35Flux", 0.0080695, 0.000279, 8},        // Q [kg/s]
    {"HelixDf35AxialVelocity", 0.56294, 0.00231, 8},   // <v_z> [m/s]
    {"HelixDf25AxialVelocity", 0.55465, 0.00748, 8},   // <v_z> [m/s]
};

const Reference& reference(const std::string& name) {
  for (const Reference& r : kReferences)
    if (name == r.name) return r;
  throw std::invalid_argument("no reference for flow case " + name);
}

class FlowTier : public ::testing::TestWithParam<FlowCase> {};

}  // namespace

// How GoogleTest prints a case (instead of its bytes).
void PrintTo(const FlowCase& c, std::ostream* os) { *os << c.name; }

namespace {

TEST_P(FlowTier, MatchesItsReferenceWithinTheSeedSpread) {
  const FlowCase& c = GetParam();
  const Reference& ref = reference(c.name);
  const FlowResult result = run_flow(c.scene(1), c.settle_time);
  EXPECT_FALSE(result.jammed);
  const double tolerance = 4 * ref.standard_deviation * std::sqrt(1 + 1.0 / ref.seeds);
  EXPECT_NEAR(c.value(result), ref.mean, tolerance) << c.observable << " against " << ref.seeds << " seeds";
}

INSTANTIATE_TEST_SUITE_P(Cases, FlowTier, ::testing::ValuesIn(flow_cases()),
                         [](const ::testing::TestParamInfo<FlowCase>& info) { return info.param.name; });

}  // namespace
}  // namespace pipeflow::testing
