// ThreadChooser on given rates: a team that pays keeps running, with smaller ones tried once a while; a
// team stalled by a busy machine gives way to a smaller one, or to one thread, until it pays again.
#include "thread_chooser.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>

namespace pipeflow::worker {
namespace {

// Runs `seconds` of blocks of 1/8 s (exact in binary, so that windows fill to the block), each at the
// rate of the number of threads running it; returns the seconds spent on each number.
std::map<int, double> run_for(ThreadChooser& chooser, double seconds, const std::function<double(int)>& rate) {
  std::map<int, double> on;
  constexpr double kBlock = 0.125;
  for (long block = 0, blocks = std::lround(seconds / kBlock); block < blocks; ++block) {
    const int threads = chooser.threads();
    on[threads] += kBlock;
    chooser.ran(rate(threads) * kBlock, kBlock);
  }
  return on;
}

// The same for a team and one thread: the seconds spent on one thread.
double run_for(ThreadChooser& chooser, double seconds, double rate_one, double rate_team) {
  return run_for(chooser, seconds, [&](int threads) { return threads == 1 ? rate_one : rate_team; })[1];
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

TEST(ThreadChooser, OfATeamAndItsHalvingsTheFastestRunsAndTheOthersAreTriedEachRetry) {
  // Eight threads on a machine where four of its cores are busy: four threads run fastest.
  const std::map<int, double> rates{{8, 2.0}, {4, 3.0}, {2, 1.9}, {1, 1.0}};
  const auto rate = [&](int threads) { return rates.at(threads); };
  ThreadChooser chooser(8, 1.0, 60.0);
  EXPECT_EQ(chooser.team(), 8);
  run_for(chooser, 1.0, rate);
  EXPECT_EQ(chooser.threads(), 4) << "after the team's first window, the halvings in turn";
  run_for(chooser, 1.0, rate);
  EXPECT_EQ(chooser.threads(), 2);
  run_for(chooser, 1.0, rate);
  EXPECT_EQ(chooser.threads(), 1);
  run_for(chooser, 1.0, rate);
  EXPECT_EQ(chooser.threads(), 4) << "and the fastest goes on";
  // 600 s: a round of the three others, 1 s each, after each 60 s on four threads.
  std::map<int, double> on = run_for(chooser, 600, rate);
  EXPECT_NEAR(on[4], 600 - 3 * 9, 3.01);
  for (const int threads : {8, 2, 1}) EXPECT_NEAR(on[threads], 9, 1.01) << threads << " threads";
}

TEST(ThreadChooser, ATeamOfSixTriesThreeAndOneThread) {
  ThreadChooser chooser(6, 1.0, 60.0);
  const std::map<int, double> on =
      run_for(chooser, 5.0, [](int threads) { return threads == 3 ? 5.0 : threads == 1 ? 2.0 : 1.0; });
  EXPECT_EQ(on, (std::map<int, double>{{6, 1.0}, {3, 3.0}, {1, 1.0}}))
      << "the team's window, three threads', one thread's, then three threads on";
  EXPECT_EQ(chooser.threads(), 3);
}

TEST(ThreadChooser, ShortBlocksAddUpToAWindow) {
  ThreadChooser chooser(4, 1.0, 60.0);
  for (int block = 0; block < 99; ++block) chooser.ran(1e3, 0.01);
  EXPECT_EQ(chooser.threads(), 4) << "0.99 s: the window is not full";
  chooser.ran(1e3, 0.02);
  EXPECT_EQ(chooser.threads(), 2) << "the first halving is tried";
}

}  // namespace
}  // namespace pipeflow::worker
