// The summary as JSON: valid, complete, null where a value does not exist.
#include <gtest/gtest.h>
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include "run_summary.h"

namespace pipeflow::worker {
namespace {

google::protobuf::Struct parsed(const RunSummary& summary) {
  google::protobuf::Struct json;
  const std::string text = to_json(summary);
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(text, &json).ok()) << text;
  return json;
}

RunSummary jammed_before_settling() {
  RunSummary s;
  s.particles = 108;
  s.steps = 1369436;
  s.samples = 0;
  s.settle_time = 1.0;
  s.jammed = true;
  s.jam_time = 0.322;
  s.stopped_early = true;
  s.effects = {"hertz", "wall"};
  s.timestep_rule = R"(a "quoted" \ rule)";
  s.derived = {{"", "slabs", std::int64_t{77}, ""}, {"particle_wall", "a_n", 8.4e-6, "s"}};
  s.output = "run.h5";
  return s;
}

TEST(RunSummary, JsonHasNullWhereThereIsNoValue) {
  const auto json = parsed(jammed_before_settling());
  const auto& f = json.fields();
  EXPECT_TRUE(f.at("mass_flux").has_null_value());  // no sample after the settle time
  EXPECT_TRUE(f.at("mean_axial_velocity").has_null_value());
  EXPECT_TRUE(f.at("mass_flux_z0_sigma").has_null_value());
  EXPECT_TRUE(f.at("saved_state").has_null_value());
  EXPECT_EQ(f.at("jam_time").number_value(), 0.322);
  EXPECT_TRUE(f.at("jammed").bool_value());
  EXPECT_EQ(f.at("steps").number_value(), 1369436);
  EXPECT_EQ(f.at("timestep_rule").string_value(), R"(a "quoted" \ rule)");
  EXPECT_EQ(f.at("effects").list_value().values(1).string_value(), "wall");
  const auto& derived = f.at("derived").struct_value().fields();
  EXPECT_EQ(derived.at("slabs").number_value(), 77);
  EXPECT_EQ(derived.at("particle_wall").struct_value().fields().at("a_n").number_value(), 8.4e-6);
}

TEST(RunSummary, JsonKeepsEveryDigit) {
  RunSummary s = jammed_before_settling();
  s.samples = 3;
  s.mass_flux = 0.1 + 0.2;  // 0.30000000000000004
  s.jam_time.reset();
  const auto json = parsed(s);
  EXPECT_EQ(json.fields().at("mass_flux").number_value(), 0.1 + 0.2);
  EXPECT_TRUE(json.fields().at("jam_time").has_null_value());
}

TEST(RunSummary, TextSaysWhenThereAreNoStatistics) {
  const std::string text = to_text(jammed_before_settling());
  EXPECT_NE(text.find("none: the run ended before the settle time, t = 1 s"), std::string::npos) << text;
  EXPECT_NE(text.find("yes, from t = 0.322 s (run stopped)"), std::string::npos) << text;
  EXPECT_NE(text.find("particle_wall.a_n = 8.4e-06 s"), std::string::npos) << text;
}

}  // namespace
}  // namespace pipeflow::worker
