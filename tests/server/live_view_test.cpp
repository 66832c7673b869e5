// The live view's window of field rows: bounded per job and in total, whatever the workers send.
#include <gtest/gtest.h>

#include "live_view.h"

namespace pipeflow::server {
namespace {

v1::FieldRow row(std::uint64_t sample, int slabs = 1000) {
  v1::FieldRow row;
  row.set_sample(sample);
  row.set_time(1e-3 * static_cast<double>(sample + 1));
  for (int z = 0; z < slabs; ++z) {
    row.add_packing_fraction(0.5);
    row.add_slab_mass_flux(0.1);
  }
  return row;
}

// About 16 kB; no row below sample 16384 is larger (smaller samples take fewer varint bytes).
const std::size_t kRowBytes = row(16383).ByteSizeLong();

TEST(LiveView, HoldsAJobsLatestRowsWithinItsBound) {
  LiveView live({.bytes_per_job = 10 * kRowBytes, .bytes_total = 1000 * kRowBytes});
  const JobId job{1};
  for (std::uint64_t sample = 0; sample < 100; ++sample) EXPECT_EQ(live.add_row(job, row(sample)), sample + 1);
  EXPECT_LE(live.bytes(), 10 * kRowBytes);
  const LiveView::HeldRows held = live.rows_from(job, 0);
  ASSERT_EQ(held.rows.size(), 10u) << "the window is full: the latest ten rows";
  EXPECT_EQ(held.first, 90u) << "rows 0 to 89 are no longer held";
  for (std::size_t i = 0; i < held.rows.size(); ++i) EXPECT_EQ(held.rows[i].sample(), 90 + i);
  EXPECT_EQ(live.rows_from(job, 95).rows.size(), 5u);
  EXPECT_EQ(live.rows_from(job, 95).rows.front().sample(), 95u);
  EXPECT_TRUE(live.rows_from(job, 100).rows.empty());
  EXPECT_EQ(live.rows_from(job, 100).first, 100u) << "the next row to come";
}

TEST(LiveView, ResentRowsAreIgnoredAndAGapStartsTheWindowAgain) {
  LiveView live;
  const JobId job{1};
  for (std::uint64_t sample = 0; sample < 5; ++sample) live.add_row(job, row(sample));
  EXPECT_EQ(live.add_row(job, row(2)), 5u) << "a resent row is taken once";
  EXPECT_EQ(live.rows_from(job, 0).rows.size(), 5u);
  // The server restarted, or the worker dropped rows it could not send: it goes on at sample 40.
  EXPECT_EQ(live.add_row(job, row(40)), 41u);
  const LiveView::HeldRows held = live.rows_from(job, 5);
  EXPECT_EQ(held.first, 40u) << "rows 5 to 39 never came";
  ASSERT_EQ(held.rows.size(), 1u);
  EXPECT_EQ(live.bytes(), row(40).ByteSizeLong());
}

TEST(LiveView, TheTotalBoundTakesFinishedJobsRowsFirst) {
  LiveView live({.bytes_per_job = 100 * kRowBytes, .bytes_total = 30 * kRowBytes});
  const JobId finished{1}, running{2}, other{3};
  for (std::uint64_t sample = 0; sample < 20; ++sample) live.add_row(finished, row(sample));
  live.finish(finished);
  for (std::uint64_t sample = 0; sample < 20; ++sample) live.add_row(running, row(sample));
  EXPECT_LE(live.bytes(), 30 * kRowBytes);
  EXPECT_EQ(live.rows_from(running, 0).rows.size(), 20u) << "the running job keeps its rows";
  EXPECT_EQ(live.rows_from(finished, 0).rows.size(), 10u) << "the finished job's oldest rows went";
  for (std::uint64_t sample = 0; sample < 50; ++sample) live.add_row(other, row(sample));
  EXPECT_LE(live.bytes(), 30 * kRowBytes) << "bounded whatever the running jobs send";
  EXPECT_TRUE(live.rows_from(finished, 0).rows.empty());
  EXPECT_FALSE(live.rows_from(other, 0).rows.empty());
  EXPECT_EQ(live.rows_from(other, 0).rows.back().sample(), 49u) << "the newest row is always held";
}

TEST(LiveView, RowsOfJobsFinishedLongAgoGo) {
  LiveView live;
  for (JobId job{1}; job.value <= static_cast<std::int64_t>(LiveView::kKeptFinished) + 1; ++job.value) {
    live.add_row(job, row(0));
    live.finish(job);
  }
  EXPECT_TRUE(live.rows_from(JobId{1}, 0).rows.empty());
  EXPECT_EQ(live.rows_from(JobId{2}, 0).rows.size(), 1u);
  EXPECT_EQ(live.bytes(), LiveView::kKeptFinished * row(0).ByteSizeLong());
}

}  // namespace
}  // namespace pipeflow::server
