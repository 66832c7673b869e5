// The store's form of a job: a scene stored with its resolved form, hash and axis values reads back as
// it went in, and a job of schema version 1 is upgraded as the server would store it today.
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

TEST(JobMessages, AVersion1JobIsResolvedAndHashedForTheServersCode) {
  const JobStore::Upgrade upgrade = version1_upgrade("1.2.3");
  const auto upgraded = upgrade({testing::kTinyFlowScene, "pipe.diameter_ratio=4\nseed=3\n"});
  ASSERT_TRUE(upgraded.ok()) << upgraded.status().message();
  const v1::Scene resolved = scene::prepare_scene(scene::parse_scene(testing::kTinyFlowScene, "tiny", false)).resolved;
  EXPECT_EQ(upgraded->resolved_text, scene::print_scene(resolved));
  EXPECT_EQ(upgraded->hash, canonical_scene_hash(resolved, "1.2.3"));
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
