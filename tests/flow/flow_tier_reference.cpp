// Regenerates the references that test_flow_tier.cpp stores: runs every case of the flow tier for seeds
// 1..M and prints, per case, the mean and standard deviation of its value over the seeds, as a line of
// the test's reference table.
//
//   build/tests/flow/flow_tier_reference [M]     M = 8 by default; about 70 s of one core per seed
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "flow/flow_cases.h"

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 8;
  if (seeds < 2) {
    std::fprintf(stderr, "usage: flow_tier_reference [M >= 2]\n");
    return 2;
  }
  for (const pipeflow::testing::FlowCase& c : pipeflow::testing::flow_cases()) {
    double sum = 0, sum_squares = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      const double v = c.value(pipeflow::testing::run_flow(c.scene(seed), c.settle_time));
      sum += v;
      sum_squares += v * v;
    }
    const double mean = sum / seeds;
    const double deviation = std::sqrt((sum_squares - seeds * mean * mean) / (seeds - 1));
    std::printf("    {\"%s\", %.5g, %.3g, %d},  // %s\n", c.name, mean, deviation, seeds, c.observable);
    std::fflush(stdout);
  }
}
