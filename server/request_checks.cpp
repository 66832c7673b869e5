#include "request_checks.h"

#include <algorithm>
#include <tuple>

#include "pipeflow/v1/limits.h"
#include "result_file.h"
#include "rpc_status.h"

namespace pipeflow::server {
namespace {

// A submission's request id is the client's: at most 128 printable ASCII characters (a UUID has 36).
grpc::Status check_request_id(const std::string& request_id) {
  if (auto refused = size_limit("request_id", request_id.size(), v1::limits::kRequestIdBytes); !refused.ok())
    return refused;
  if (!std::all_of(request_id.begin(), request_id.end(), [](char c) { return c > ' ' && c < 127; }))
    return invalid_argument("request_id", "holds a character that is not printable ASCII");
  return grpc::Status::OK;
}

// A name's or a label key's characters: A-Z a-z 0-9 . _ -, the first a letter or a digit.
bool is_name(const std::string& text) {
  const auto letter_or_digit = [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
  };
  const auto allowed = [&](char c) { return letter_or_digit(c) || c == '.' || c == '_' || c == '-'; };
  return !text.empty() && letter_or_digit(text[0]) && std::all_of(text.begin(), text.end(), allowed);
}

grpc::Status check_name(const std::string& text, const std::string& field) {
  if (auto refused = size_limit(field, text.size(), v1::limits::kNameBytes); !refused.ok()) return refused;
  if (!is_name(text))
    return invalid_argument(field, "is " + quoted_value(text) +
                                       ": use 1 to 64 of A-Z a-z 0-9 . _ -, starting with a letter or a digit");
  return grpc::Status::OK;
}

// The page size and token of a listing, into the filter's limit and offset.
template <class Filter>
grpc::Status check_page(std::uint32_t page_size, const std::string& page_token, Filter& filter) {
  if (page_size > kMaxPageSize)
    return invalid_argument("page_size",
                            "is " + std::to_string(page_size) + "; at most " + std::to_string(kMaxPageSize));
  filter.limit = page_size == 0 ? kDefaultPageSize : page_size;
  if (!page_token.empty()) {
    // A page token is the offset this server gave as text: digits only, no sign, no spaces.
    const bool digits = page_token.size() <= 18 && std::all_of(page_token.begin(), page_token.end(), [](char c) {
      return c >= '0' && c <= '9';
    });
    if (!digits) return invalid_argument("page_token", "is not one this server gave");
    filter.offset = std::stoll(page_token);
  }
  return grpc::Status::OK;
}

// The axes' paths and text values over their limits, named by their place in the request.
void oversized_axes(const google::protobuf::RepeatedPtrField<v1::SweepAxis>& axes, const std::string& prefix,
                    std::vector<scene::SceneProblem>& problems) {
  for (int i = 0; i < axes.size(); ++i) {
    const v1::SweepAxis& axis = axes[i];
    const std::string at = prefix + "axes[" + std::to_string(i) + "]";
    const auto check = [&](const std::string& field, std::size_t bytes, std::size_t limit) {
      if (bytes > limit)
        problems.push_back({at + field, "is " + std::to_string(bytes) + " bytes; at most " + std::to_string(limit)});
    };
    check(".path", axis.path().size(), v1::limits::kAxisPathBytes);
    for (int v = 0; v < axis.text_values_size(); ++v)
      check(".text_values[" + std::to_string(v) + "]", axis.text_values(v).size(), v1::limits::kAxisTextValueBytes);
    oversized_axes(axis.linked(), at + ".linked", problems);
  }
}

// The job of an attempt a call names by its job id and attempt token (`prefix` is where the two fields
// sit in the request).
Checked<JobId> attempt_job(const std::string& job_id, const std::string& token, const std::string& prefix = "") {
  auto id = job_id_field(job_id, prefix + "job_id");
  if (std::holds_alternative<grpc::Status>(id)) return id;
  if (auto refused = size_limit(prefix + "attempt_token", token.size(), v1::limits::kIdBytes); !refused.ok())
    return refused;
  return id;
}

}  // namespace

Checked<Naming> check_naming(const std::string& name, const google::protobuf::RepeatedPtrField<v1::Label>& labels,
                             const std::string& prefix) {
  Naming naming;
  if (!name.empty()) {
    if (auto refused = check_name(name, prefix + "name"); !refused.ok()) return refused;
    // A name of an id's form would be taken for that id where a client accepts either.
    if (parse_job_id(name) || parse_sweep_id(name))
      return invalid_argument(prefix + "name", "is " + quoted_value(name) + ", which reads as an id");
    naming.name = name;
  }
  if (labels.size() > static_cast<int>(v1::limits::kMaxLabels))
    return invalid_argument(prefix + "labels", "are " + std::to_string(labels.size()) + "; at most " +
                                                   std::to_string(v1::limits::kMaxLabels));
  for (int i = 0; i < labels.size(); ++i) {
    const std::string at = prefix + "labels[" + std::to_string(i) + "]";
    const v1::Label& label = labels[i];
    if (auto refused = check_name(label.key(), at + ".key"); !refused.ok()) return refused;
    if (auto refused = size_limit(at + ".value", label.value().size(), v1::limits::kLabelValueBytes); !refused.ok())
      return refused;
    if (std::any_of(label.value().begin(), label.value().end(),
                    [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; }))
      return invalid_argument(at + ".value", "holds a control character");
    naming.labels.emplace_back(label.key(), label.value());
  }
  std::sort(naming.labels.begin(), naming.labels.end());
  const auto repeated = std::adjacent_find(naming.labels.begin(), naming.labels.end(),
                                           [](const auto& a, const auto& b) { return a.first == b.first; });
  if (repeated != naming.labels.end())
    return invalid_argument(prefix + "labels", "give the key " + quoted_value(repeated->first) + " twice");
  return naming;
}

Checked<Submission<scene::PreparedScene>> check_request(const v1::SubmitRequest& request) {
  if (!request.has_scene()) return invalid_argument("scene", "is missing");
  if (auto refused = check_request_id(request.request_id()); !refused.ok()) return refused;
  auto naming = check_naming(request.name(), request.labels());
  if (const auto* error = std::get_if<grpc::Status>(&naming)) return *error;
  try {
    return Submission<scene::PreparedScene>{scene::prepare_scene(request.scene()), std::get<Naming>(std::move(naming))};
  } catch (const scene::SceneError& e) {
    return invalid_argument(e.problems(), "scene.");
  }
}

Checked<Submission<std::vector<SweepPoint>>> check_request(const v1::SubmitSweepRequest& request,
                                                           std::size_t max_points) {
  if (!request.has_sweep()) return invalid_argument("sweep", "is missing");
  if (auto refused = check_request_id(request.request_id()); !refused.ok()) return refused;
  auto naming = check_naming(request.name(), request.labels());
  if (const auto* error = std::get_if<grpc::Status>(&naming)) return *error;
  std::vector<scene::SceneProblem> oversized;
  oversized_axes(request.sweep().axes(), "sweep.", oversized);
  if (!oversized.empty()) return invalid_argument(oversized);
  try {
    return Submission<std::vector<SweepPoint>>{expand_sweep(request.sweep(), max_points),
                                               std::get<Naming>(std::move(naming))};
  } catch (const SweepTooLargeError& e) {
    return resource_exhausted("sweep points", e.what());
  } catch (const SweepError& e) {
    return invalid_argument(e.problems(), "sweep.");
  }
}

namespace {
// A listing's name, labels and page, into its filter.
template <class Request, class Filter>
grpc::Status check_listing(const Request& request, Filter& filter) {
  auto naming = check_naming(request.name(), request.labels());
  if (const auto* error = std::get_if<grpc::Status>(&naming)) return *error;
  filter.name = std::get<Naming>(naming).name;
  filter.labels = std::get<Naming>(naming).labels;
  return check_page(request.page_size(), request.page_token(), filter);
}
}  // namespace

Checked<JobFilter> check_request(const v1::ListJobsRequest& request) {
  JobFilter filter;
  if (!request.sweep_id().empty()) {
    const auto sweep = sweep_id_field(request.sweep_id(), "sweep_id");
    if (const auto* error = std::get_if<grpc::Status>(&sweep)) return *error;
    filter.sweep = std::get<SweepId>(sweep);
  }
  switch (request.state()) {
    case v1::JOB_STATE_UNSPECIFIED: break;
    case v1::QUEUED: filter.state = JobState::queued; break;
    case v1::RUNNING: filter.state = JobState::running; break;
    case v1::SUCCEEDED: filter.state = JobState::succeeded; break;
    case v1::FAILED: filter.state = JobState::failed; break;
    case v1::CANCELLED: filter.state = JobState::cancelled; break;
    default: return invalid_argument("state", "is " + std::to_string(request.state()) + ": no such state");
  }
  if (auto refused = check_listing(request, filter); !refused.ok()) return refused;
  return filter;
}

Checked<SweepFilter> check_request(const v1::ListSweepsRequest& request) {
  SweepFilter filter;
  if (auto refused = check_listing(request, filter); !refused.ok()) return refused;
  return filter;
}

Checked<JobOrSweep> check_request(const v1::DeleteRequest& request) {
  return job_or_sweep_id_field(request.id(), "id");
}

Checked<JobId> check_request(const v1::GetJobRequest& request) { return job_id_field(request.job_id(), "job_id"); }
Checked<JobId> check_request(const v1::GetResultRequest& request) { return job_id_field(request.job_id(), "job_id"); }
Checked<JobOrSweep> check_request(const v1::CancelRequest& request) { return job_or_sweep_id_field(request.id(), "id"); }
Checked<JobOrSweep> check_request(const v1::RetryRequest& request) { return job_or_sweep_id_field(request.id(), "id"); }

Checked<SweepId> check_request(const v1::GetStudyRequest& request) {
  if (!v1::StudyFit_IsValid(request.fit()))
    return invalid_argument("fit", "is " + std::to_string(request.fit()) + ": no such fit");
  return sweep_id_field(request.sweep_id(), "sweep_id");
}

Checked<JobOrSweep> check_request(const v1::WatchRequest& request) {
  auto id = job_or_sweep_id_field(request.id(), "id");
  if (const auto* target = std::get_if<JobOrSweep>(&id);
      target && request.field_rows() && !std::holds_alternative<JobId>(*target))
    return invalid_argument("field_rows", "is for watching one job, not a sweep");
  return id;
}

grpc::Status check_request(const v1::ClaimRequest& request) {
  if (request.worker_id().empty()) return invalid_argument("worker_id", "is empty");
  if (request.code_version().empty()) return invalid_argument("code_version", "is empty");
  for (const auto& [field, bytes, limit] :
       {std::tuple("worker_id", request.worker_id().size(), v1::limits::kWorkerIdBytes),
        std::tuple("code_version", request.code_version().size(), v1::limits::kCodeVersionBytes)})
    if (auto refused = size_limit(field, bytes, limit); !refused.ok()) return refused;
  return grpc::Status::OK;
}

Checked<JobId> check_request(const v1::HeartbeatRequest& request) {
  return attempt_job(request.job_id(), request.attempt_token());
}

Checked<JobId> check_request(const v1::GetCheckpointRequest& request) {
  return attempt_job(request.job_id(), request.attempt_token());
}

Checked<JobId> check_request(const v1::ReleaseRequest& request) {
  auto id = attempt_job(request.job_id(), request.attempt_token());
  if (std::holds_alternative<grpc::Status>(id)) return id;
  if (auto refused = size_limit("reason", request.reason().size(), v1::limits::kReleaseReasonBytes); !refused.ok())
    return refused;
  return id;
}

Checked<JobId> check_request(const v1::UploadHeader& header) {
  return attempt_job(header.job_id(), header.attempt_token(), "header.");
}

grpc::Status check_request(const v1::UploadEnd& end) {
  if (!end.has_summary() && !end.has_failure())
    return invalid_argument("end.outcome", "is missing: a summary or a failure");
  if (end.has_failure() && end.failure().kind() == v1::FAILURE_KIND_UNSPECIFIED)
    return invalid_argument("end.failure.kind", "is unspecified");
  if (end.has_failure() && !v1::FailureKind_IsValid(end.failure().kind()))
    return invalid_argument("end.failure.kind", "is " + std::to_string(end.failure().kind()) + ": no such kind");
  if (end.has_summary() && end.result_size() == 0)
    return invalid_argument("end.result_size", "is 0: a finished run has a file");
  if (auto refused =
          size_limit("end.failure.message", end.failure().message().size(), v1::limits::kFailureMessageBytes);
      !refused.ok())
    return refused;
  return size_limit("end.summary", end.summary().ByteSizeLong(), v1::limits::kSummaryBytes);
}

grpc::Status check_request(const v1::CheckpointEnd& end) {
  if (end.size() == 0) return invalid_argument("end.size", "is 0: a checkpoint is a file");
  return grpc::Status::OK;
}

grpc::Status check_chunk(const v1::ResultChunk& chunk, const std::string& field) {
  if (chunk.data().size() > kMaxResultChunkBytes) return resource_exhausted(field + ".data", "chunks are at most 1 MiB");
  return grpc::Status::OK;
}

}  // namespace pipeflow::server
