// The client's stdout formats, its display of error details and its exit codes.
#include "output.h"

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "exit_codes.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "job_table.h"
#include "status_display.h"
#include "study_output.h"

namespace pipeflow::client {
namespace {

// Columns a line takes: its code points.
std::size_t display_columns(const std::string& line) {
  std::size_t columns = 0;
  for (char c : line) columns += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  return columns;
}

std::string printed(const Table& table, OutputFormat format) {
  std::ostringstream out;
  print_table(out, table, format);
  return out.str();
}

Table study_like_table() {
  return Table{{{"point"}, {"runs"}, {"Q", "Q [kg/s]", true}, {"jammed"}},
               {{std::string("a"), std::uint64_t{3}, MeanWithError{0.006881, 0.00012}, true},
                {std::string("b, \"c\""), std::uint64_t{10}, Cell{}, Cell{}}}};
}

TEST(ClientTable, AlignsColumnsByCodePointsAndDropsTrailingBlanks) {
  EXPECT_EQ(printed(study_like_table(), OutputFormat::table),
            "point   runs  Q [kg/s]            jammed\n"
            "a       3     0.006881 ± 0.00012  yes\n"
            "b, \"c\"  10\n");
}

TEST(ClientTable, FormatsNumbersPercentAndEmptyCells) {
  const Table table{{{"x"}, {"progress"}, {"n"}, {"empty"}},
                    {{1234567.0, Percent{41.6}, std::uint64_t{18446744073709551615u}, Cell{}}}};
  EXPECT_EQ(printed(table, OutputFormat::table),
            "x          progress  n                     empty\n"
            "1.235e+06  42%       18446744073709551615\n");
}

TEST(ClientCsv, QuotesCommasQuotesAndLineBreaksAndSplitsEstimates) {
  EXPECT_EQ(printed(study_like_table(), OutputFormat::csv),
            "point,runs,Q_mean,Q_se,jammed\n"
            "a,3,0.006881,0.00012,true\n"
            "\"b, \"\"c\"\"\",10,,,\n");
  EXPECT_EQ(csv_field("plain"), "plain");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(csv_field("carriage\r"), "\"carriage\r\"");
  EXPECT_EQ(csv_field(""), "");
}

TEST(ClientTable, WrapsTheWidestColumnSoThatNoLineIsWiderThan100) {
  const std::string label = "texture={ helix { wavelength: 0.023 } }, particles.fill_fraction=0.15, "
                            "pipe.diameter_ratio=2.5, measure.settle_time=1";
  const Table table{{{"point"}, {"Q", "Q [kg/s]", true}, {"note"}},
                    {{label, MeanWithError{0.006881, 0.00012}, std::string("short")}}};
  const std::string text = printed(table, OutputFormat::table);
  std::istringstream lines(text);
  std::string line, rejoined;
  int count = 0;
  while (std::getline(lines, line)) {
    EXPECT_LE(display_columns(line), kTableWidth) << line;
    ++count;
  }
  EXPECT_GT(count, 2) << "the long point goes on over a second line\n" << text;
  EXPECT_NE(text.find("0.006881 ± 0.00012  short"), std::string::npos) << text;
  EXPECT_NE(text.find("measure.settle_time=1"), std::string::npos) << text;
}

TEST(ClientTable, WrapsTextAtSpacesAndCutsAWordWiderThanTheLine) {
  EXPECT_EQ(wrapped("one two three", 7), (std::vector<std::string>{"one two", "three"}));
  EXPECT_EQ(wrapped("σσσσσ ab", 3), (std::vector<std::string>{"σσσ", "σσ", "ab"}));
  EXPECT_EQ(wrapped("", 5), (std::vector<std::string>{""}));
}

TEST(ClientTable, HasNoJsonOfItsOwn) {
  EXPECT_THROW(printed(study_like_table(), OutputFormat::json), std::logic_error);
}

// Every JSON is protobuf's mapping of a message (pipeflow::to_json): proto field names, 64-bit integers
// as strings, fields without presence at their defaults, unset optional fields and messages left out.
TEST(ClientJson, IsTheMessageInProtobufsMapping) {
  v1::Job job;
  job.set_id("j9");
  job.set_state(v1::SUCCEEDED);
  job.set_scene_hash(18446744073709551615u);
  job.mutable_summary()->set_particles(230);
  job.mutable_summary()->set_mass_flux(0.1 + 0.2);
  std::ostringstream out;
  print_json(out, job);
  const std::string json = out.str();
  EXPECT_EQ(json.back(), '\n');
  EXPECT_EQ(json.find('\n'), json.size() - 1) << "one line";
  v1::Job back;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &back).ok()) << json;
  EXPECT_EQ(back.SerializeAsString(), job.SerializeAsString());
  for (const char* expected : {"\"scene_hash\":\"18446744073709551615\"", "\"particles\":\"230\"",
                               "\"mass_flux\":0.30000000000000004", "\"state\":\"SUCCEEDED\"",
                               "\"attempts\":0", "\"worker_id\":\"\"", "\"point_values\":[]"})
    EXPECT_NE(json.find(expected), std::string::npos) << expected << " in " << json;
  for (const char* absent : {"jam_time", "checkpoint_step", "\"failure\"", "sceneHash"})
    EXPECT_EQ(json.find(absent), std::string::npos) << absent << " in " << json;
}

TEST(ClientRecord, PrintsKeyValueLinesOrOneCsvRow) {
  const std::vector<Column> columns{{"id"}, {"cancelled"}};
  const std::vector<Cell> values{std::string("s3"), std::uint64_t{4}};
  std::ostringstream table, csv;
  print_record(table, columns, values, OutputFormat::table);
  print_record(csv, columns, values, OutputFormat::csv);
  EXPECT_EQ(table.str(), "id: s3\ncancelled: 4\n");
  EXPECT_EQ(csv.str(), "id,cancelled\ns3,4\n");
}

// A textures comparison as the server answers it, of a row at another pipe than the paper's.
v1::Study textures_study() {
  v1::Study study;
  study.set_sweep_id("s4");
  study.add_parameters("texture");
  study.add_parameters("pipe.diameter_ratio");
  v1::StudyRow& row = *study.add_rows();
  for (const auto& [path, value] : {std::pair{"texture", "{ helix { wavelength: 0.025 } }"},
                                    std::pair{"pipe.diameter_ratio", "3.5"}}) {
    v1::AxisValue& point = *row.add_point_values();
    point.set_path(path);
    point.set_value(value);
  }
  row.set_runs(2);
  row.set_succeeded(2);
  row.mutable_mass_flux()->set_mean(0.0041);
  row.mutable_mass_flux()->set_standard_error(0.0002);
  v1::FitResult& fit = *study.add_fits();
  fit.set_law("the paper's Fig. 13 values, of Df 2.5, Vf 0.15, lambda 23 mm, beside each row: <v_z>, Q, "
              "sigma(mdot0), jammed fraction");
  const std::string label = " [helix, lambda 25 mm, pipe.diameter_ratio=3.5]";
  for (const std::string name : {"<v_z>", "Q", "sigma(mdot0)", "jammed fraction"}) {
    v1::FittedParameter& p = *fit.add_parameters();
    p.set_name(name + label);
    p.set_value(0.612345);
    p.set_standard_error(0.0123);
  }
  fit.add_notes("helix, lambda 25 mm, pipe.diameter_ratio=3.5: Df 3.5, lambda 25 mm, not Fig. 13's conditions: "
                "no paper values beside it");
  fit.set_points(1);
  return study;
}

TEST(ClientStudy, FitTableNamesWhatItComparesAgainstAndFitsIn100Columns) {
  std::ostringstream out, err;
  print_study(out, err, textures_study(), true, OutputFormat::table);
  const std::string text = out.str();
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) EXPECT_LE(display_columns(line), kTableWidth) << line;
  EXPECT_NE(text.find("\nfit: the paper's Fig. 13 values, of Df 2.5, Vf 0.15, lambda 23 mm"), std::string::npos)
      << text;
  EXPECT_NE(text.find("\nnote: helix, lambda 25 mm, pipe.diameter_ratio=3.5: Df 3.5"), std::string::npos) << text;
  EXPECT_NE(text.find("\nparameter "), std::string::npos) << "the fit's own table follows its law\n" << text;
  EXPECT_NE(text.find("Q [helix, lambda 25 mm, pipe.diameter_ratio=3.5]"), std::string::npos) << text;
  EXPECT_EQ(err.str(), "");
}

TEST(ClientStudy, FitCsvKeepsTheLawInAColumnAndTheNotesOnStderr) {
  std::ostringstream out, err;
  print_study(out, err, textures_study(), true, OutputFormat::csv);
  EXPECT_EQ(out.str().substr(0, out.str().find('\n')), "law,parameter,value_mean,value_se,paper");
  EXPECT_NE(out.str().find("\n\"the paper's Fig. 13 values, of Df 2.5"), std::string::npos) << out.str();
  EXPECT_EQ(err.str(), "s4: helix, lambda 25 mm, pipe.diameter_ratio=3.5: Df 3.5, lambda 25 mm, not Fig. 13's "
                       "conditions: no paper values beside it\n");
}

TEST(ClientStudy, JsonIsTheStudyMessageWithItsRowsFitsAndNotes) {
  std::ostringstream out, err;
  print_study(out, err, textures_study(), true, OutputFormat::json);
  v1::Study back;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(out.str(), &back).ok()) << out.str();
  EXPECT_EQ(back.SerializeAsString(), textures_study().SerializeAsString());
  EXPECT_NE(out.str().find("\"notes\":[\"helix, lambda 25 mm"), std::string::npos) << out.str();
}

v1::Job running_job() {
  v1::Job job;
  job.set_id("j7");
  job.set_sweep_id("s1");
  auto* value = job.add_point_values();
  value->set_path("pipe.diameter_ratio");
  value->set_value("4");
  value = job.add_point_values();
  value->set_path("seed");
  value->set_value("2");
  job.set_state(v1::RUNNING);
  job.mutable_progress()->set_step(250);
  job.mutable_progress()->set_total_steps(1000);
  job.set_worker_id("host:12");
  for (const auto& [key, value] : {std::pair{"campaign", "helix"}, std::pair{"owner", "ana"}}) {
    v1::Label& label = *job.add_labels();
    label.set_key(key);
    label.set_value(value);
  }
  return job;
}

TEST(ClientJobs, TableShowsPointProgressWorkerAndLabels) {
  std::ostringstream out;
  print_jobs(out, {running_job()}, OutputFormat::csv);
  EXPECT_EQ(out.str(),
            "id,name,sweep,point,state,progress,Q,jammed,attempts,worker,labels\n"
            "j7,,s1,\"pipe.diameter_ratio=4, seed=2\",running,25,,false,0,host:12,\"campaign=helix, owner=ana\"\n");
}

TEST(ClientJobs, JsonIsAnArrayOfJobsWithIdAndState) {
  v1::Job done = running_job();
  done.set_id("j8");
  done.set_state(v1::SUCCEEDED);
  std::ostringstream out;
  print_jobs(out, {running_job(), done}, OutputFormat::json);
  const std::string json = out.str();
  EXPECT_EQ(json.front(), '[');
  EXPECT_NE(json.find("\"id\":\"j7\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"state\":\"RUNNING\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"id\":\"j8\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"state\":\"SUCCEEDED\""), std::string::npos) << json;
}

TEST(ClientJobs, StatesAreNamedInLowerCase) {
  EXPECT_EQ(state_name(v1::CANCELLED), "cancelled");
  const auto states = named_states();
  ASSERT_EQ(states.size(), 5u);
  EXPECT_EQ(states.front(), std::make_pair(std::string("queued"), v1::QUEUED));
  EXPECT_EQ(states.back(), std::make_pair(std::string("cancelled"), v1::CANCELLED));
}

TEST(ClientJobs, ProgressPutsTheJamStateBeforeTheSpeed) {
  v1::Progress progress;
  progress.set_step(1);
  progress.set_total_steps(4);
  progress.set_simulated_time(0.5);
  progress.set_mass_flux(0.0069);
  progress.set_particle_steps_per_second(5.6e7);
  EXPECT_EQ(progress_text(progress), "25%, t = 0.5 s, Q = 0.0069 kg/s, flowing, 5.6e+07 particle-steps/s");
  progress.set_below_jam_speed_since(0.25);
  EXPECT_EQ(progress_text(progress),
            "25%, t = 0.5 s, Q = 0.0069 kg/s, below jam speed since t = 0.25 s, 5.6e+07 particle-steps/s");
  progress.set_jammed(true);
  progress.set_total_steps(0);  // no step count: no percent
  EXPECT_EQ(progress_text(progress), "t = 0.5 s, Q = 0.0069 kg/s, jammed, 5.6e+07 particle-steps/s");
}

std::string serialized(const google::rpc::Status& status) {
  std::string bytes;
  status.SerializeToString(&bytes);
  return bytes;
}

// The lines print_status writes under its first for a call that failed with these details and a message
// that says none of them.
std::vector<std::string> detail_lines(const std::string& error_details) {
  std::ostringstream out;
  print_status(out, grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "call failed", error_details));
  std::istringstream printed(out.str());
  std::string line;
  std::getline(printed, line);
  EXPECT_EQ(line, "pipeflow: INVALID_ARGUMENT: call failed");
  std::vector<std::string> lines;
  while (std::getline(printed, line)) lines.push_back(line);
  return lines;
}

TEST(ClientErrorDetails, ListsEveryViolationOnItsOwnLine) {
  google::rpc::Status status;
  status.set_code(3);
  google::rpc::BadRequest bad_request;
  auto* violation = bad_request.add_field_violations();
  violation->set_field("scene.pipe.diameter_ratio");
  violation->set_description("0.5: must be > 1");
  violation = bad_request.add_field_violations();
  violation->set_field("scene.run.duration");
  violation->set_description("required");
  status.add_details()->PackFrom(bad_request);
  google::rpc::ResourceInfo resource;
  resource.set_resource_type("job");
  resource.set_resource_name("j42");
  status.add_details()->PackFrom(resource);
  google::rpc::PreconditionFailure precondition;
  auto* failure = precondition.add_violations();
  failure->set_type("JOB_STATE");
  failure->set_subject("j42");
  failure->set_description("job j42 is running: only failed or cancelled jobs are retried");
  status.add_details()->PackFrom(precondition);
  google::rpc::QuotaFailure quota;
  auto* exceeded = quota.add_violations();
  exceeded->set_subject("sweep points");
  exceeded->set_description("120000 points: at most 100000");
  status.add_details()->PackFrom(quota);

  EXPECT_EQ(detail_lines(serialized(status)),
            (std::vector<std::string>{"  scene.pipe.diameter_ratio: 0.5: must be > 1",
                                      "  scene.run.duration: required", "  job j42",
                                      "  j42: job j42 is running: only failed or cancelled jobs are retried",
                                      "  sweep points: 120000 points: at most 100000"}));
}

TEST(ClientErrorDetails, NeverFailOnEmptyMalformedOrUnknownDetails) {
  EXPECT_TRUE(detail_lines("").empty());
  const auto malformed = detail_lines("\xff\xff\xff");
  ASSERT_EQ(malformed.size(), 1u);
  EXPECT_NE(malformed.front().find("not a google.rpc.Status"), std::string::npos);

  google::rpc::Status status;
  auto* unknown = status.add_details();
  unknown->set_type_url("type.googleapis.com/google.rpc.DebugInfo");
  auto* garbled = status.add_details();  // claims to be a BadRequest, but its bytes are not one
  garbled->set_type_url("type.googleapis.com/google.rpc.BadRequest");
  garbled->set_value("\xff\xff\xff");
  EXPECT_EQ(detail_lines(serialized(status)),
            (std::vector<std::string>{"  (a detail of type type.googleapis.com/google.rpc.DebugInfo)",
                                      "  (a detail of type type.googleapis.com/google.rpc.BadRequest)"}));
}

TEST(ClientErrorDetails, PrintStatusSaysEachProblemOnce) {
  google::rpc::Status details;
  google::rpc::ResourceInfo resource;
  resource.set_resource_type("sweep");
  resource.set_resource_name("s9");
  details.add_details()->PackFrom(resource);
  std::ostringstream out;
  print_status(out, grpc::Status(grpc::StatusCode::NOT_FOUND, "no sweep s9", serialized(details)));
  EXPECT_EQ(out.str(), "pipeflow: NOT_FOUND: no sweep s9\n");

  // The server's INVALID_ARGUMENT joins its violations into the message: they are printed one per line, once.
  google::rpc::Status problems;
  google::rpc::BadRequest bad_request;
  for (const auto& [field, description] :
       {std::pair{"scene.run.startup.duration", "is 0.3 s; must lie in (0, run.duration) = (0, 0.2 s)"},
        std::pair{"scene.measure.settle_time", "is 0.7 s; must lie in [0, run.duration) = [0, 0.2 s)"}}) {
    auto* violation = bad_request.add_field_violations();
    violation->set_field(field);
    violation->set_description(description);
  }
  problems.add_details()->PackFrom(bad_request);
  std::ostringstream joined;
  print_status(joined, grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                    "scene.run.startup.duration: is 0.3 s; must lie in (0, run.duration) = (0, 0.2 s); "
                                    "scene.measure.settle_time: is 0.7 s; must lie in [0, run.duration) = [0, 0.2 s)",
                                    serialized(problems)));
  EXPECT_EQ(joined.str(),
            "pipeflow: INVALID_ARGUMENT:\n"
            "  scene.run.startup.duration: is 0.3 s; must lie in (0, run.duration) = (0, 0.2 s)\n"
            "  scene.measure.settle_time: is 0.7 s; must lie in [0, run.duration) = [0, 0.2 s)\n");

  // A detail the message does not say is kept under it.
  std::ostringstream extra;
  print_status(extra, grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "the sweep is invalid", serialized(problems)));
  EXPECT_EQ(extra.str(),
            "pipeflow: INVALID_ARGUMENT: the sweep is invalid\n"
            "  scene.run.startup.duration: is 0.3 s; must lie in (0, run.duration) = (0, 0.2 s)\n"
            "  scene.measure.settle_time: is 0.7 s; must lie in [0, run.duration) = [0, 0.2 s)\n");

  std::ostringstream bare;
  print_status(bare, grpc::Status(grpc::StatusCode::UNAVAILABLE, "failed to connect"));
  EXPECT_EQ(bare.str(), "pipeflow: UNAVAILABLE: failed to connect\n");
}

TEST(ClientExitCodes, OneForEachKindOfFailure) {
  using grpc::StatusCode;
  const std::pair<StatusCode, ExitCode> expected[] = {
      {StatusCode::OK, ExitCode::ok},
      {StatusCode::CANCELLED, ExitCode::other},
      {StatusCode::UNKNOWN, ExitCode::other},
      {StatusCode::INVALID_ARGUMENT, ExitCode::bad_input},
      {StatusCode::DEADLINE_EXCEEDED, ExitCode::unreachable},
      {StatusCode::NOT_FOUND, ExitCode::not_found},
      {StatusCode::ALREADY_EXISTS, ExitCode::other},
      {StatusCode::PERMISSION_DENIED, ExitCode::unauthorized},
      {StatusCode::RESOURCE_EXHAUSTED, ExitCode::resource_exhausted},
      {StatusCode::FAILED_PRECONDITION, ExitCode::failed_precondition},
      {StatusCode::ABORTED, ExitCode::other},
      {StatusCode::OUT_OF_RANGE, ExitCode::bad_input},
      {StatusCode::UNIMPLEMENTED, ExitCode::other},
      {StatusCode::INTERNAL, ExitCode::other},
      {StatusCode::UNAVAILABLE, ExitCode::unreachable},
      {StatusCode::DATA_LOSS, ExitCode::other},
      {StatusCode::UNAUTHENTICATED, ExitCode::unauthorized},
  };
  for (const auto& [status, exit_code] : expected)
    EXPECT_EQ(static_cast<int>(exit_code_for(status)), static_cast<int>(exit_code)) << code_name(status);
  EXPECT_EQ(static_cast<int>(ExitCode::jobs_unsuccessful), 8);
}

}  // namespace
}  // namespace pipeflow::client
