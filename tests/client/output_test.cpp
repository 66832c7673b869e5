// The client's stdout formats, its display of error details and its exit codes.
#include "output.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "exit_codes.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "job_table.h"
#include "status_display.h"

namespace pipeflow::client {
namespace {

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

TEST(ClientJson, GivesOneObjectPerRowWithEstimatesAsTwoKeys) {
  EXPECT_EQ(
      printed(study_like_table(), OutputFormat::json),
      "[\n"
      "  {\"point\": \"a\", \"runs\": 3, \"Q_mean\": 0.006881, \"Q_se\": 0.00012, \"jammed\": true},\n"
      "  {\"point\": \"b, \\\"c\\\"\", \"runs\": 10, \"Q_mean\": null, \"Q_se\": null, \"jammed\": null}\n"
      "]\n");
  EXPECT_EQ(printed(Table{{{"id"}}, {}}, OutputFormat::json), "[]\n");
}

TEST(ClientJson, EscapesQuotesBackslashesAndControlCharactersButNotUtf8) {
  EXPECT_EQ(json_quoted("say \"hi\"\\ now"), "\"say \\\"hi\\\"\\\\ now\"");
  EXPECT_EQ(json_quoted("a\nb\tc\rd"), "\"a\\nb\\tc\\rd\"");
  EXPECT_EQ(json_quoted(std::string("bell\x07", 5)), "\"bell\\u0007\"");
  EXPECT_EQ(json_quoted("σ ± ṁ"), "\"σ ± ṁ\"");
}

TEST(ClientJson, WritesNumbersThatReadBackExactlyAndNoNaN) {
  const Table table{{{"third"}, {"nan"}, {"inf"}, {"percent"}},
                    {{1.0 / 3.0, std::nan(""), std::numeric_limits<double>::infinity(), Percent{50}}}};
  EXPECT_EQ(printed(table, OutputFormat::json),
            "[\n  {\"third\": 0.3333333333333333, \"nan\": null, \"inf\": null, \"percent\": 50}\n]\n");
}

TEST(ClientRecord, PrintsKeyValueLinesOrOneCsvRowOrOneObject) {
  const std::vector<Column> columns{{"id"}, {"cancelled"}};
  const std::vector<Cell> values{std::string("s3"), std::uint64_t{4}};
  std::ostringstream table, csv, json;
  print_record(table, columns, values, OutputFormat::table);
  print_record(csv, columns, values, OutputFormat::csv);
  print_record(json, columns, values, OutputFormat::json);
  EXPECT_EQ(table.str(), "id: s3\ncancelled: 4\n");
  EXPECT_EQ(csv.str(), "id,cancelled\ns3,4\n");
  EXPECT_EQ(json.str(), "{\"id\": \"s3\", \"cancelled\": 4}\n");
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
