// ThreadChooser on given rates: a team that pays keeps running, with one thread tried once a while; a
// team stalled by a busy machine gives way to one thread until it pays again.
#include "thread_chooser.h"

#include <gtest/gtest.h>

#include <cmath>

namespace pipeflow::worker {
namespace {

// Runs `seconds` of blocks of 1/8 s (exact in binary, so that windows fill to the block) at the rate of
// whichever choice is running; returns the seconds spent on one thread.
double run_for(ThreadChooser& chooser, double seconds, double rate_one, double rate_team) {
  double on_one = 0;
  constexpr double kBlock = 0.125;
  for (long block = 0, blocks = std::lround(seconds / kBlock); block < blocks; ++block) {
    const bool one = chooser.threads() == 1;
    if (one) on_one += kBlock;
    chooser.ran((one ? rate_one : rate_team) * kBlock, kBlock);
  }
  return on_one;
}

TEST(ThreadChooser, OneThreadAloneHasNothingToChoose) {
  ThreadChooser chooser(1);
  EXPECT_NEAR(run_for(chooser, 200, 2.0, 1.0), 200, 1e-9) << "every block on one thread";
  EXPECT_EQ(chooser.team(), 1);
}

TEST(ThreadChooser, ATeamThatPaysRunsWithOneThreadTriedForAWindowEachRetry) {
  ThreadChooser chooser(2, /*window=*/1.0, /*retry=*/60.0);
  EXPECT_EQ(chooser.threads(), 2) << "the team first";
  run_for(chooser, 1.0, 1.0, 1.9);
  EXPECT_EQ(chooser.threads(), 1) << "after the team's first window, one thread is tried";
  run_for(chooser, 1.0, 1.0, 1.9);
  EXPECT_EQ(chooser.threads(), 2) << "and the faster team goes on";
  // 600 s: a trial of 1 s each 60 s of the team.
  const double on_one = run_for(chooser, 600, 1.0, 1.9);
  EXPECT_NEAR(on_one, 10, 1.01);
  EXPECT_EQ(chooser.team(), 2);
}

TEST(ThreadChooser, ATeamStalledByBusyCoresGivesWayToOneThreadUntilItPaysAgain) {
  ThreadChooser chooser(2, 1.0, 60.0);
  run_for(chooser, 2.0, 1.0, 1.0 / 50);  // the team's window, then one thread's
  EXPECT_EQ(chooser.threads(), 1);
  // The team is tried for a window each 60 s and loses each time.
  EXPECT_NEAR(run_for(chooser, 600, 1.0, 1.0 / 50), 590, 1.01);
  // The cores are free again: the team's next trial wins, and it stays.
  run_for(chooser, 61, 1.0, 1.9);
  EXPECT_EQ(chooser.threads(), 2);
  EXPECT_NEAR(run_for(chooser, 120, 1.0, 1.9), 2, 1.01);
}

TEST(ThreadChooser, ShortBlocksAddUpToAWindow) {
  ThreadChooser chooser(4, 1.0, 60.0);
  for (int block = 0; block < 99; ++block) chooser.ran(1e3, 0.01);
  EXPECT_EQ(chooser.threads(), 4) << "0.99 s: the window is not full";
  chooser.ran(1e3, 0.02);
  EXPECT_EQ(chooser.threads(), 1);
}

}  // namespace
}  // namespace pipeflow::worker
