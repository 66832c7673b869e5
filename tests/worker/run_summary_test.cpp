// The summary for people and as JSON (pipeflow::to_json): protobuf's mapping, complete, zeros and every digit
// included.
#include "summary/run_summary.h"

#include <gtest/gtest.h>
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include "pipeflow/v1/json_mapping.h"

namespace pipeflow::summary {
namespace {

v1::RunSummary jammed_before_settling() {
  v1::RunSummary s;
  s.set_particles(108);
  s.set_steps(1369436);
  s.set_samples(0);
  s.set_settle_time(1.0);
  s.set_jammed(true);
  s.set_jam_time(0.322);
  s.set_stopped_early(true);
  s.set_threads(3);
  s.add_effects("hertz");
  s.add_effects("wall");
  s.set_timestep_rule(R"(a "quoted" \ rule)");
  v1::DerivedValue* slabs = s.add_derived();
  slabs->set_name("slabs");
  slabs->set_count(77);
  v1::DerivedValue* a_n = s.add_derived();
  a_n->set_group("particle_wall");
  a_n->set_name("a_n");
  a_n->set_number(8.4e-6);
  a_n->set_unit("s");
  return s;
}

google::protobuf::Struct parsed(const std::string& json) {
  google::protobuf::Struct parsed;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(json, &parsed).ok()) << json;
  return parsed;
}

TEST(RunSummary, JsonIsTheProtoMappingWithEveryField) {
  const v1::RunSummary s = jammed_before_settling();
  const std::string json = to_json(s);
  v1::RunSummary back;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &back).ok()) << json;
  EXPECT_EQ(back.SerializeAsString(), s.SerializeAsString());

  const google::protobuf::Struct object = parsed(json);
  const auto& f = object.fields();
  EXPECT_EQ(f.at("mass_flux").number_value(), 0);  // no sample after the settle time: present, 0
  EXPECT_EQ(f.at("samples").string_value(), "0");  // 64-bit integers are strings in the mapping
  EXPECT_EQ(f.at("steps").string_value(), "1369436");
  EXPECT_EQ(f.at("jam_time").number_value(), 0.322);
  EXPECT_TRUE(f.at("jammed").bool_value());
  EXPECT_EQ(f.at("timestep_rule").string_value(), R"(a "quoted" \ rule)");
  EXPECT_EQ(f.at("effects").list_value().values(1).string_value(), "wall");
  EXPECT_EQ(f.at("startup_effects").list_value().values_size(), 0);
  EXPECT_EQ(f.at("neighbor_rebuilds").string_value(), "0");
  const auto& derived = f.at("derived").list_value();
  ASSERT_EQ(derived.values_size(), 2);
  const auto& slabs = derived.values(0).struct_value().fields();
  EXPECT_EQ(slabs.at("name").string_value(), "slabs");
  EXPECT_EQ(slabs.at("group").string_value(), "");
  EXPECT_EQ(slabs.at("count").string_value(), "77");
  const auto& a_n = derived.values(1).struct_value().fields();
  EXPECT_EQ(a_n.at("group").string_value(), "particle_wall");
  EXPECT_EQ(a_n.at("number").number_value(), 8.4e-6);
  EXPECT_EQ(a_n.at("unit").string_value(), "s");
}

TEST(RunSummary, JsonKeepsEveryDigitAndLeavesOutAnUnsetJamTime) {
  v1::RunSummary s = jammed_before_settling();
  s.set_samples(3);
  s.set_mass_flux(0.1 + 0.2);  // 0.30000000000000004
  s.clear_jam_time();
  const auto json = parsed(to_json(s));
  EXPECT_EQ(json.fields().at("mass_flux").number_value(), 0.1 + 0.2);
  EXPECT_FALSE(json.fields().contains("jam_time"));
}

TEST(RunSummary, TextSaysWhenThereAreNoStatistics) {
  const std::string text = to_text(jammed_before_settling());
  EXPECT_NE(text.find("none: the run ended before the settle time, t = 1 s"), std::string::npos) << text;
  EXPECT_NE(text.find("yes, from t = 0.322 s (run stopped)"), std::string::npos) << text;
  EXPECT_NE(text.find("    slabs = 77\n"), std::string::npos) << text;
  EXPECT_NE(text.find("particle_wall.a_n = 8.4e-06 s"), std::string::npos) << text;
}

TEST(RunSummary, TextGivesTheTimeOutsideTheCoreAsAShareOfTheWallTime) {
  v1::RunSummary s = jammed_before_settling();
  s.set_wall_time(10);
  s.set_wall_time_outside_core(0.05);
  EXPECT_NE(to_text(s).find("  outside the core's steps    0.050 s (0.50 % of it"), std::string::npos) << to_text(s);
}

TEST(RunSummary, TextRowsShareOneColumn) {
  EXPECT_NE(to_text(jammed_before_settling()).find("  particles                   108\n"), std::string::npos);
  EXPECT_NE(to_text(jammed_before_settling()).find("  threads                     3\n"), std::string::npos);
  EXPECT_EQ(text_row("output", "run.h5"), "  output                      run.h5\n");
}

}  // namespace
}  // namespace pipeflow::summary
