// watch's time left: the rate of simulated time between two progress reports, and how it is written.
#include "watch_display.h"

#include <gtest/gtest.h>

#include <sstream>

#include "common/clock_time.h"

namespace pipeflow::client {
namespace {

using std::chrono::seconds;

TEST(WatchTimeLeft, FollowsTheRateOfSimulatedTime) {
  const WatchClock::time_point start{};
  // 0.1 s of simulated time in 20 s of wall time, at step 1000 of 10000 (t = 0.2 s of 2 s): 1.8 s left,
  // 360 s of wall time.
  const ProgressSample first{start, 0.1, 500}, latest{start + seconds(20), 0.2, 1000};
  const auto left = seconds_left(first, latest, 10000);
  ASSERT_TRUE(left.has_value());
  EXPECT_NEAR(*left, 360.0, 1e-9);
  EXPECT_NEAR(*seconds_left(first, {start + seconds(20), 2.0, 10000}, 10000), 0.0, 1e-12);  // the last step
}

TEST(WatchTimeLeft, UnknownBeforeTheRateIs) {
  const WatchClock::time_point start{};
  const ProgressSample only{start, 0.1, 500};
  EXPECT_FALSE(seconds_left(only, only, 10000).has_value());  // one report
  EXPECT_FALSE(seconds_left(only, {start + seconds(5), 0.1, 500}, 10000).has_value());  // no time gained
  EXPECT_FALSE(seconds_left({start, 0, 0}, {start + seconds(5), 0, 0}, 0).has_value());  // not started
}

// As pipeflow-worker run's progress bar writes it.
TEST(WatchTimeLeft, IsWrittenAsHoursMinutesSeconds) {
  EXPECT_EQ(clock_time(0), "0:00:00");
  EXPECT_EQ(clock_time(44.6), "0:00:45");
  EXPECT_EQ(clock_time(59.4), "0:00:59");
  EXPECT_EQ(clock_time(245), "0:04:05");
  EXPECT_EQ(clock_time(3600), "1:00:00");
  EXPECT_EQ(clock_time(7830), "2:10:30");
  EXPECT_EQ(clock_time(3 * 86400 + 4 * 3600 + 59), "76:00:59");  // hours past a day
  EXPECT_EQ(clock_time(-3), "0:00:00");                          // never negative
}

v1::WatchEvent running(double simulated_time, std::uint64_t step) {
  v1::WatchEvent event;
  v1::Job& job = *event.add_jobs();
  job.set_id("j1");
  job.set_state(v1::RUNNING);
  job.mutable_progress()->set_simulated_time(simulated_time);
  job.mutable_progress()->set_step(step);
  job.mutable_progress()->set_total_steps(10000);
  return event;
}

TEST(WatchTimeLeft, WatchedJobsMeasureFromTheFirstReportOfAnAttempt) {
  const WatchClock::time_point start{};
  WatchedJobs watched;
  watched.apply(running(0.1, 500), start);
  EXPECT_FALSE(watched.seconds_left(watched.jobs()[0]).has_value());
  watched.apply(running(0.2, 1000), start + seconds(20));
  EXPECT_NEAR(*watched.seconds_left(watched.jobs()[0]), 360.0, 1e-9);
  // The same report again (a reopened stream) changes nothing.
  watched.apply(running(0.2, 1000), start + seconds(30));
  EXPECT_NEAR(*watched.seconds_left(watched.jobs()[0]), 360.0, 1e-9);
  // A new attempt, back at its checkpoint: the rate starts over.
  watched.apply(running(0.15, 750), start + seconds(40));
  EXPECT_FALSE(watched.seconds_left(watched.jobs()[0]).has_value());
}

TEST(WatchTimeLeft, TheLogLineOfARunningJobEndsWithIt) {
  const WatchClock::time_point start{};
  WatchedJobs watched;
  std::ostringstream log;
  WatchDisplay display(log, false, watched);
  watched.apply(running(0.1, 500), start);
  watched.apply(running(0.2, 1000), start + seconds(20));
  display.finish();
  EXPECT_NE(log.str().find("j1 running: 10%, t = 0.2 s"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find(", ETA 0:06:00\n"), std::string::npos) << log.str();
}

}  // namespace
}  // namespace pipeflow::client
