#pragma once
// What each call's request must hold before the store is asked anything: ids that parse, fields within
// pipeflow/v1/limits.h, a valid scene or sweep. Each check returns what its handler goes on with, or the
// refusal: INVALID_ARGUMENT naming the field, RESOURCE_EXHAUSTED for a sweep over its point limit or an
// oversized chunk. They are functions of the request alone, so that tests/fuzz/fuzz_requests.cpp can drive
// them with any bytes.
#include <grpcpp/support/status.h>

#include <variant>
#include <vector>

#include "job_store.h"
#include "pipeflow/v1/service.pb.h"
#include "scene/scene_preparation.h"
#include "sweep.h"

namespace pipeflow::server {

template <class T>
using Checked = std::variant<T, grpc::Status>;
using JobOrSweep = std::variant<JobId, SweepId>;

// ListJobs' pages: this many jobs unless the request asks for fewer or more, and at most kMaxPageSize.
inline constexpr std::uint32_t kDefaultPageSize = 1000;
inline constexpr std::uint32_t kMaxPageSize = 10000;

// A name and labels (service.proto's Names and Label), of a submission or of a filter, with the labels
// ordered by key; `prefix` is where the fields sit in the request. INVALID_ARGUMENT names the field.
Checked<Naming> check_naming(const std::string& name, const google::protobuf::RepeatedPtrField<v1::Label>& labels,
                             const std::string& prefix = "");

// A submission as checked: what it submits, with its name and labels.
template <class T>
struct Submission {
  T submitted;
  Naming naming;
};

// The client's calls.
Checked<Submission<scene::PreparedScene>> check_request(const v1::SubmitRequest& request);
Checked<Submission<std::vector<SweepPoint>>> check_request(const v1::SubmitSweepRequest& request,
                                                           std::size_t max_points = kDefaultMaxSweepPoints);
Checked<JobFilter> check_request(const v1::ListJobsRequest& request);
Checked<SweepFilter> check_request(const v1::ListSweepsRequest& request);
Checked<JobOrSweep> check_request(const v1::DeleteRequest& request);
Checked<JobId> check_request(const v1::GetJobRequest& request);
Checked<JobId> check_request(const v1::GetResultRequest& request);
Checked<JobOrSweep> check_request(const v1::CancelRequest& request);
Checked<JobOrSweep> check_request(const v1::RetryRequest& request);
Checked<SweepId> check_request(const v1::GetStudyRequest& request);
Checked<JobOrSweep> check_request(const v1::WatchRequest& request);

// The worker's calls. An upload's header and end are checked as the messages arrive; its chunks by
// check_chunk, with `field` naming where the chunk sits.
grpc::Status check_request(const v1::ClaimRequest& request);
Checked<JobId> check_request(const v1::HeartbeatRequest& request);
Checked<JobId> check_request(const v1::GetCheckpointRequest& request);
Checked<JobId> check_request(const v1::ReleaseRequest& request);
Checked<JobId> check_request(const v1::UploadHeader& header);
grpc::Status check_request(const v1::UploadEnd& end);
grpc::Status check_request(const v1::CheckpointEnd& end);
grpc::Status check_chunk(const v1::ResultChunk& chunk, const std::string& field);

}  // namespace pipeflow::server
