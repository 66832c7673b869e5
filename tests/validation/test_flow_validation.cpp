// Steady flux, helix reduction and jamming at the paper's scale (L = 1 m), through the DEM core.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "fits.h"
#include "support/flow_run.h"

namespace pipeflow::dem {
namespace {

using testing::paper_scene;
using testing::run_flow;
using testing::with_helix;
using testing::with_startup_helix;

TEST(PaperFlow, SmoothFluxAndHelixLawAtDf35) {
  // docs/physics.md §11.1: Q0(3.5) in [6.5, 7.4]e-3 kg/s (the Beverloo fit and the helix series' Q0).
  const testing::FlowResult smooth = run_flow(with_startup_helix(paper_scene(3.5, 0.15, 1.5)), 0.7);
  EXPECT_GE(smooth.mass_flux, 6.5e-3);
  EXPECT_LE(smooth.mass_flux, 7.4e-3);
  EXPECT_FALSE(smooth.jammed);
  // Eqn 9 at lambda = 25 mm, Q/Q0 = 1 - B x, against the Q0 of the same N and seed (§11.3: compare
  // ratios): B within +-0.05 of the paper's 0.74 (text) to 0.75 (caption), §11.2. Measured 2026-12-12:
  // Q/Q0 = 0.448, B = 0.760.
  const testing::FlowResult helix = run_flow(with_helix(paper_scene(3.5, 0.15, 1.0)), 0.4);
  const double b = (1 - helix.mass_flux / smooth.mass_flux) / fits::helix_x(3.5 * 1.2e-3, 0.025);
  EXPECT_GE(b, 0.74 - 0.05);
  EXPECT_LE(b, 0.75 + 0.05);
}

TEST(PaperFlow, SmoothPipeAtDf25JamsNearThePapersT50) {
  // docs/physics.md §10.4 at Vf = 0.175: onset t0 = 0.012 / Vf^2 = 0.39 s (0.1 % of runs jammed), half the
  // runs jammed by t50 = t0 + tau = 2.0 s. If runs jam at a constant rate after t0 (the paper gives no
  // shape), the median of 4 runs lies in [0.79, 5.1] s with 95 % probability. Measured for seeds 1-4 of
  // examples/studies/fig3-jamming-reduced.sweep (its timestep T_col/84, 2026-12-12): all jammed, the first
  // at 1.59 s, median 1.89 s.
  std::vector<double> jam_times;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const testing::FlowResult r = run_flow(paper_scene(2.5, 0.175, 6.0, 1.0, seed), 0.0);
    if (!r.jammed) continue;
    EXPECT_GE(r.jam_time, 0.39) << "seed " << seed << " jammed before the paper's onset";
    jam_times.push_back(r.jam_time);
  }
  ASSERT_GE(jam_times.size(), 3u) << "fewer than 3 of 4 runs jammed within 6 s: the median is not defined";
  std::sort(jam_times.begin(), jam_times.end());
  const double median = (jam_times[1] + jam_times[2]) / 2;  // an unjammed run counts as the longest
  EXPECT_GE(median, 0.79);
  EXPECT_LE(median, 5.1);
}

TEST(PaperFlow, HelixPreventsJammingAtDf25) {
  // Fig. 5: no jam with a helix at Df = 2.5, Vf = 0.175. <v_z> between the flux laws' 0.43 (eqn 9) and
  // 0.45 m/s (eqn 11) and the stripe speed of 0.71 m/s the paper reads off its diagram (docs/physics.md
  // §10.5, §11.3; there at Vf = 0.15 and lambda = 23 mm), with 0.03 m/s to spare. Measured 2026-12-12:
  // 0.55 m/s.
  const testing::FlowResult r = run_flow(with_helix(paper_scene(2.5, 0.175, 3.0)), 0.5);
  EXPECT_FALSE(r.jammed);
  EXPECT_GE(r.mean_axial_velocity, 0.40);
  EXPECT_LE(r.mean_axial_velocity, 0.74);
}

}  // namespace
}  // namespace pipeflow::dem
