// The store's form of a job: a scene stored with its resolved form, code, hash and axis values reads back
// as it went in, a server of new code never reuses a result of old code, and a job of schema version 1
// is upgraded as a job of the code it was submitted under.
#include "job_messages.h"

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include "scene/scene_file.h"
#include "scene/scene_preparation.h"
#include "support/test_support.h"
#include "sweep.h"

namespace pipeflow::server {
namespace {

using google::protobuf::util::MessageDifferencer;

v1::AxisValue axis_value(const std::string& path, const std::string& value) {
  v1::AxisValue axis;
  axis.set_path(path);
  axis.set_value(value);
  return axis;
}

TEST(JobMessages, AStoredSceneKeepsItsResolvedFormHashAndAxisValues) {
  const v1::Scene given = scene::parse_scene(testing::kTinyFlowScene, "tiny", false);
  const v1::Scene resolved = scene::prepare_scene(given).resolved;
  const std::vector<v1::AxisValue> values = {axis_value("pipe.diameter_ratio", "4"),
                                             axis_value("run.startup", "{duration: 0.001}")};
  const SceneToRun stored = scene_to_run(given, resolved, "1.2.3", 5, values);
  EXPECT_EQ(stored.code_version, "1.2.3");
  EXPECT_EQ(stored.hash, canonical_scene_hash(resolved, "1.2.3"));
  EXPECT_NE(stored.hash, canonical_scene_hash(resolved, "1.2.4"));
  EXPECT_EQ(stored.sweep_point, 5);
  EXPECT_TRUE(MessageDifferencer::Equals(scene::parse_scene(stored.text, "stored", false), given));
  EXPECT_TRUE(MessageDifferencer::Equals(scene::parse_scene(stored.resolved_text, "stored", false), resolved));

  Job job;
  job.point_values = stored.point_values;
  const std::vector<v1::AxisValue> read = point_values_of(job);
  ASSERT_EQ(read.size(), 2u);
  for (std::size_t i = 0; i < read.size(); ++i) EXPECT_TRUE(MessageDifferencer::Equals(read[i], values[i]));
}

TEST(JobMessages, AJobAndASweepCarryTheirNamesAndLabelsByKey) {
  Job job;
  job.id = JobId{4};
  job.name = "smoke";
  job.labels = {{"campaign", "helix"}, {"owner", "ana"}};
  const LiveView live;
  const v1::Job message = to_message(job, live, {});
  EXPECT_EQ(message.name(), "smoke");
  ASSERT_EQ(message.labels_size(), 2);
  EXPECT_EQ(message.labels(0).key(), "campaign");
  EXPECT_EQ(message.labels(1).value(), "ana");
  job.name.reset();
  EXPECT_TRUE(to_message(job, live, {}).name().empty());

  Sweep sweep;
  sweep.id = SweepId{3};
  sweep.created_at = Timestamp(std::chrono::seconds(1'800'000'000));
  sweep.name = "study";
  sweep.labels = {{"owner", "ana"}};
  sweep.job_counts[static_cast<int>(JobState::succeeded)] = 3;
  sweep.job_counts[static_cast<int>(JobState::running)] = 1;
  const v1::SweepSummary summary = to_message(sweep);
  EXPECT_EQ(summary.id(), "s3");
  EXPECT_EQ(summary.name(), "study");
  ASSERT_EQ(summary.labels_size(), 1);
  EXPECT_EQ(summary.labels(0).key(), "owner");
  EXPECT_EQ(summary.points(), 4u);
  EXPECT_EQ(summary.counts().succeeded(), 3u);
  EXPECT_EQ(summary.counts().running(), 1u);
  EXPECT_EQ(summary.counts().queued(), 0u);
  EXPECT_EQ(summary.created_at().seconds(), 1'800'000'000);
}

// The database of a server whose code changed: a result of the old code is never that of a new
// submission, which is queued for the new code; the old code still finds its own.
TEST(JobMessages, AServerOfNewCodeDoesNotReuseAResultOfOldCode) {
  const v1::Scene given = scene::parse_scene(testing::kTinyFlowScene, "tiny", false);
  const v1::Scene resolved = scene::prepare_scene(given).resolved;
  const testing::ScratchDir scratch;
  const std::filesystem::path path = scratch / "pipeflow.db";
  const Timestamp now{};
  JobId old_result;
  {
    auto old_server = JobStore::open(path, {});
    ASSERT_TRUE(old_server.ok()) << old_server.status().message();
    ASSERT_TRUE(old_server->submit(scene_to_run(given, resolved, "0.1.0+old"), std::nullopt, false, now).ok());
    const auto claimed = old_server->claim("worker", "0.1.0+old", std::chrono::seconds(30), now);
    ASSERT_TRUE(claimed.ok() && claimed->has_value());
    old_result = (*claimed)->job.id;
    ASSERT_TRUE(old_server->complete(old_result, (*claimed)->token, "results/old.h5", "{}", now).ok());
  }
  auto new_server = JobStore::open(path, {});
  ASSERT_TRUE(new_server.ok()) << new_server.status().message();
  const auto submitted = new_server->submit(scene_to_run(given, resolved, "0.1.0+new"), std::nullopt, false, now);
  ASSERT_TRUE(submitted.ok()) << submitted.status().message();
  EXPECT_FALSE(submitted->reused);
  EXPECT_EQ(submitted->job.state, JobState::queued);
  EXPECT_EQ(submitted->job.code_version, "0.1.0+new");
  const SceneToRun in_sweep = scene_to_run(given, resolved, "0.1.0+new");
  const auto sweep = new_server->create_sweep("spec", std::span(&in_sweep, 1), false, now);
  ASSERT_TRUE(sweep.ok()) << sweep.status().message();
  EXPECT_EQ(sweep->jobs_in(JobState::queued), 1);
  const auto old_again = new_server->submit(scene_to_run(given, resolved, "0.1.0+old"), std::nullopt, false, now);
  ASSERT_TRUE(old_again.ok()) << old_again.status().message();
  EXPECT_TRUE(old_again->reused);
  EXPECT_EQ(old_again->job.id, old_result);
}

TEST(JobMessages, AVersion1JobIsResolvedAndHashedForTheCodeItWasSubmittedUnder) {
  const JobStore::Upgrade upgrade = version1_upgrade();
  const auto upgraded = upgrade({testing::kTinyFlowScene, "pipe.diameter_ratio=4\nseed=3\n"});
  ASSERT_TRUE(upgraded.ok()) << upgraded.status().message();
  const v1::Scene resolved = scene::prepare_scene(scene::parse_scene(testing::kTinyFlowScene, "tiny", false)).resolved;
  EXPECT_EQ(upgraded->resolved_text, scene::print_scene(resolved));
  EXPECT_EQ(upgraded->hash, canonical_scene_hash(resolved, JobStore::kLegacyCodeVersion));
  Job job;
  job.point_values = upgraded->point_values;
  const std::vector<v1::AxisValue> read = point_values_of(job);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_TRUE(MessageDifferencer::Equals(read[0], axis_value("pipe.diameter_ratio", "4")));
  EXPECT_TRUE(MessageDifferencer::Equals(read[1], axis_value("seed", "3")));

  const auto broken = upgrade({"particles { count: -5 }", ""});
  ASSERT_FALSE(broken.ok());
  EXPECT_EQ(broken.status().code(), StatusCode::failed_precondition);
  EXPECT_NE(broken.status().message().find("no longer loads"), std::string::npos) << broken.status().message();
}

}  // namespace
}  // namespace pipeflow::server
