// The checks of each call's request before the store is asked (server/request_checks.h). The service
// tests send the common refusals through gRPC; these pin the checks' edges, and tests/fuzz drives them
// with any bytes.
#include "request_checks.h"

#include <gtest/gtest.h>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "scene/scene_file.h"
#include "support/test_support.h"

namespace pipeflow::server {
namespace {

// The field the refusal names: its first BadRequest violation's.
template <class T>
std::string refused_field(const Checked<T>& checked) {
  const auto* status = std::get_if<grpc::Status>(&checked);
  if (!status) return "(accepted)";
  google::rpc::Status details;
  google::rpc::BadRequest bad_request;
  if (status->error_code() != grpc::StatusCode::INVALID_ARGUMENT || !details.ParseFromString(status->error_details()) ||
      details.details_size() == 0 || !details.details(0).UnpackTo(&bad_request) ||
      bad_request.field_violations_size() == 0)
    return "(refused otherwise: " + status->error_message() + ")";
  return bad_request.field_violations(0).field();
}

std::string refused_field(const grpc::Status& status) { return refused_field(Checked<bool>(status)); }

void set_tiny_scene(v1::Scene& scene) { scene = scene::parse_scene(testing::kTinyFlowScene, "tiny", false); }

TEST(RequestChecks, APageTokenIsTheDigitsOfAnOffsetAndNothingElse) {
  v1::ListJobsRequest request;
  request.set_page_token("40");
  const auto filter = check_request(request);
  ASSERT_TRUE(std::holds_alternative<JobFilter>(filter));
  EXPECT_EQ(std::get<JobFilter>(filter).offset, 40);
  EXPECT_EQ(std::get<JobFilter>(filter).limit, kDefaultPageSize);
  for (const char* token : {"-1", "+5", " 5", "5 ", "0x10", "99999999999999999999", "4e2"}) {
    request.set_page_token(token);
    EXPECT_EQ(refused_field(check_request(request)), "page_token") << token;
  }
}

TEST(RequestChecks, EnumValuesOutsideTheContractAreRefusedNamingTheField) {
  v1::ListJobsRequest list;
  list.set_state(static_cast<v1::JobState>(99));
  EXPECT_EQ(refused_field(check_request(list)), "state");

  v1::GetStudyRequest study;
  study.set_sweep_id("s1");
  study.set_fit(static_cast<v1::StudyFit>(99));
  EXPECT_EQ(refused_field(check_request(study)), "fit");

  v1::UploadEnd end;
  end.mutable_failure()->set_kind(static_cast<v1::FailureKind>(99));
  EXPECT_EQ(refused_field(check_request(end)), "end.failure.kind");
  end.mutable_failure()->set_kind(v1::FAILURE_KIND_UNSPECIFIED);
  EXPECT_EQ(refused_field(check_request(end)), "end.failure.kind");
  end.mutable_failure()->set_kind(v1::WORKER_ERROR);
  EXPECT_TRUE(check_request(end).ok());
}

TEST(RequestChecks, ASweepOverItsPointLimitIsRefusedAsExhaustedNotAsInvalid) {
  v1::SubmitSweepRequest request;
  set_tiny_scene(*request.mutable_sweep()->mutable_base());
  v1::SweepAxis& seeds = *request.mutable_sweep()->add_axes();
  seeds.set_path("seed");
  seeds.mutable_range()->set_first(1);
  seeds.mutable_range()->set_count(3);
  v1::SweepAxis& diameters = *request.mutable_sweep()->add_axes();
  diameters.set_path("pipe.diameter_ratio");
  diameters.add_values(3.5);
  diameters.add_values(4);
  ASSERT_EQ(refused_field(check_request(request, 6)), "(accepted)");
  EXPECT_EQ(std::get<Submission<std::vector<SweepPoint>>>(check_request(request, 6)).submitted.size(), 6u);
  const auto refused = check_request(request, 5);
  ASSERT_TRUE(std::holds_alternative<grpc::Status>(refused));
  EXPECT_EQ(std::get<grpc::Status>(refused).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
}

TEST(RequestChecks, AnUploadsHeaderIsNamedWhereItSits) {
  v1::UploadHeader header;
  header.set_job_id("j1");
  header.set_attempt_token(std::string(65, 'a'));
  EXPECT_EQ(refused_field(check_request(header)), "header.attempt_token");
  header.set_job_id("s1");
  EXPECT_EQ(refused_field(check_request(header)), "header.job_id");
}

TEST(RequestChecks, ARequestIdIsPrintableAsciiWithinItsLimit) {
  v1::SubmitRequest request;
  set_tiny_scene(*request.mutable_scene());
  request.set_request_id("0c1d2e3f-4a5b");
  ASSERT_EQ(refused_field(check_request(request)), "(accepted)");
  for (const std::string& id : {std::string(129, 'x'), std::string("a b"), std::string("caf\xc3\xa9")}) {
    request.set_request_id(id);
    EXPECT_EQ(refused_field(check_request(request)), "request_id") << id;
  }
}

TEST(RequestChecks, NamesAndLabelKeysAreShortWordsThatCannotReadAsIds) {
  v1::SubmitRequest request;
  set_tiny_scene(*request.mutable_scene());
  const std::vector<std::string> accepted{"smoke", "helix-D4.5_run2", "4mm", std::string(64, 'x'), "j", "job1", "s1a"};
  for (const std::string& name : accepted) {
    request.set_name(name);
    EXPECT_EQ(refused_field(check_request(request)), "(accepted)") << name;
  }
  const std::vector<std::string> refused{std::string(65, 'x'), "-lead", ".x", "a b", "a/b", "caf\xc3\xa9", "j42", "s7"};
  for (const std::string& name : refused) {
    request.set_name(name);
    EXPECT_EQ(refused_field(check_request(request)), "name") << name;
  }
  request.clear_name();
  v1::SubmitSweepRequest sweep;
  sweep.set_name("j3");
  set_tiny_scene(*sweep.mutable_sweep()->mutable_base());
  EXPECT_EQ(refused_field(check_request(sweep)), "name");
}

TEST(RequestChecks, LabelsAreCheckedOrderedByKeyAndEachKeyOnce) {
  google::protobuf::RepeatedPtrField<v1::Label> labels;
  const auto add = [&](const std::string& key, const std::string& value) {
    v1::Label& label = *labels.Add();
    label.set_key(key);
    label.set_value(value);
  };
  add("owner", "ana");
  add("campaign", "helix, D = 4.5 mm \xc3\x98");
  const auto naming = check_naming("", labels);
  ASSERT_TRUE(std::holds_alternative<Naming>(naming));
  EXPECT_FALSE(std::get<Naming>(naming).name);
  EXPECT_EQ(std::get<Naming>(naming).labels,
            (Labels{{"campaign", "helix, D = 4.5 mm \xc3\x98"}, {"owner", "ana"}}));

  add("owner", "bob");
  EXPECT_EQ(refused_field(check_naming("", labels)), "labels");
  labels.RemoveLast();
  add("bad key", "x");
  EXPECT_EQ(refused_field(check_naming("", labels)), "labels[2].key");
  labels.Mutable(2)->set_key("note");
  labels.Mutable(2)->set_value("two\nlines");
  EXPECT_EQ(refused_field(check_naming("", labels)), "labels[2].value");
  labels.Mutable(2)->set_value(std::string(257, 'v'));
  EXPECT_EQ(refused_field(check_naming("", labels)), "labels[2].value");
  labels.Mutable(2)->set_value(std::string(256, 'v'));
  EXPECT_EQ(refused_field(check_naming("", labels)), "(accepted)");
  for (int i = 0; i < 30; ++i) add(std::to_string(i).insert(0, 1, 'k'), "");  // insert: GCC 12 misreads operator+
  EXPECT_EQ(refused_field(check_naming("", labels)), "labels") << "33 labels";

  // The same checks in a filter.
  v1::ListSweepsRequest list;
  *list.mutable_labels() = labels;
  EXPECT_EQ(refused_field(check_request(list)), "labels");
  list.clear_labels();
  list.set_name("a b");
  EXPECT_EQ(refused_field(check_request(list)), "name");
  list.set_name("study");
  list.set_page_token("x");
  EXPECT_EQ(refused_field(check_request(list)), "page_token");
  v1::DeleteRequest erase;
  erase.set_id("study");
  EXPECT_EQ(refused_field(check_request(erase)), "id");
}

}  // namespace
}  // namespace pipeflow::server
