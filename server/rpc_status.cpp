#include "rpc_status.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <iomanip>
#include <random>
#include <sstream>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "pipeflow/v1/limits.h"

namespace pipeflow::server {
namespace {

// A status travels in gRPC's metadata, which a client refuses beyond 8 KiB: the message (sent twice,
// percent-encoded once) and the details base64-encoded must fit together, whatever the request held.
constexpr std::size_t kMaxMessageBytes = 1 << 10;
constexpr std::size_t kMaxDetailBytes = 2 << 10;
constexpr int kMaxViolations = 20;

std::string clipped(const std::string& text, std::size_t bytes) {
  if (text.size() <= bytes) return text;
  std::size_t end = bytes - 3;
  while (end > 0 && (static_cast<unsigned char>(text[end]) & 0xC0) == 0x80) --end;  // not inside a UTF-8 character
  return text.substr(0, end) + "...";
}

grpc::Status with_detail(grpc::StatusCode code, const std::string& message, const google::protobuf::Message& detail) {
  const std::string text = clipped(message, kMaxMessageBytes);
  google::rpc::Status status;
  status.set_code(code);
  status.set_message(text);
  status.add_details()->PackFrom(detail);
  return grpc::Status(code, text, status.SerializeAsString());
}

}  // namespace

grpc::Status invalid_argument(const std::vector<scene::SceneProblem>& problems, const std::string& prefix) {
  google::rpc::BadRequest detail;
  std::string message;
  std::size_t told = 0;
  for (const scene::SceneProblem& problem : problems) {
    google::rpc::BadRequest::FieldViolation violation;
    violation.set_field(clipped(prefix + problem.field, kMaxDetailBytes / 8));
    violation.set_description(clipped(problem.message, kMaxDetailBytes / 4));
    if (told == kMaxViolations || detail.ByteSizeLong() + violation.ByteSizeLong() > kMaxDetailBytes) break;
    message += (message.empty() ? "" : "; ") + violation.field() + ": " + violation.description();
    *detail.add_field_violations() = std::move(violation);
    ++told;
  }
  if (told < problems.size()) {
    // The rest as one count, so that the refusal still reaches the client.
    const std::string rest = "and " + std::to_string(problems.size() - told) + " more problems";
    detail.add_field_violations()->set_description(rest);
    message = clipped(message, kMaxMessageBytes - rest.size() - 2) + "; " + rest;
  }
  return with_detail(grpc::StatusCode::INVALID_ARGUMENT, message, detail);
}

grpc::Status invalid_argument(const std::string& field, const std::string& description) {
  return invalid_argument({scene::SceneProblem{field, description}});
}

grpc::Status not_found(const std::string& resource_type, const std::string& name, const std::string& message) {
  google::rpc::ResourceInfo detail;
  detail.set_resource_type(resource_type);
  detail.set_resource_name(name);
  detail.set_description(clipped(message, kMaxMessageBytes));
  return with_detail(grpc::StatusCode::NOT_FOUND, message, detail);
}

grpc::Status failed_precondition(const std::string& type, const std::string& subject, const std::string& message) {
  google::rpc::PreconditionFailure detail;
  auto* violation = detail.add_violations();
  violation->set_type(type);
  violation->set_subject(subject);
  violation->set_description(clipped(message, kMaxMessageBytes));
  return with_detail(grpc::StatusCode::FAILED_PRECONDITION, message, detail);
}

grpc::Status resource_exhausted(const std::string& subject, const std::string& message) {
  google::rpc::QuotaFailure detail;
  auto* violation = detail.add_violations();
  violation->set_subject(subject);
  violation->set_description(clipped(message, kMaxMessageBytes));
  return with_detail(grpc::StatusCode::RESOURCE_EXHAUSTED, message, detail);
}

grpc::Status internal_error(const std::string& message) {
  // The message names SQL, paths and system errors: for the server's log, not for whoever called.
  static std::atomic<std::uint32_t> count{0};
  static const std::uint32_t origin = std::random_device()();
  std::ostringstream id;
  id << 'E' << std::hex << std::setw(8) << std::setfill('0') << (origin + count++);
  spdlog::error("internal error {}: {}", id.str(), message);
  return grpc::Status(grpc::StatusCode::INTERNAL,
                      "internal error " + id.str() + " (the server's log says what went wrong)");
}

grpc::Status unauthenticated(const std::string& message) {
  return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, message);
}

grpc::Status permission_denied(const std::string& message) {
  return grpc::Status(grpc::StatusCode::PERMISSION_DENIED, message);
}

grpc::Status size_limit(const std::string& field, std::size_t bytes, std::size_t limit) {
  if (bytes <= limit) return grpc::Status::OK;
  return invalid_argument(field, "is " + std::to_string(bytes) + " bytes; at most " + std::to_string(limit));
}

std::string quoted_value(const std::string& text) {
  if (text.size() <= v1::limits::kIdBytes) return "'" + text + "'";
  return "a text of " + std::to_string(text.size()) + " bytes";
}

std::variant<JobId, grpc::Status> job_id_field(const std::string& text, const std::string& field) {
  if (const auto job = parse_job_id(text)) return *job;
  return invalid_argument(field, "is " + quoted_value(text) + "; expected a job id (j42)");
}

std::variant<SweepId, grpc::Status> sweep_id_field(const std::string& text, const std::string& field) {
  if (const auto sweep = parse_sweep_id(text)) return *sweep;
  return invalid_argument(field, "is " + quoted_value(text) + "; expected a sweep id (s7)");
}

std::variant<std::variant<JobId, SweepId>, grpc::Status> job_or_sweep_id_field(const std::string& text,
                                                                               const std::string& field) {
  if (const auto job = parse_job_id(text)) return std::variant<JobId, SweepId>(*job);
  if (const auto sweep = parse_sweep_id(text)) return std::variant<JobId, SweepId>(*sweep);
  return invalid_argument(field, "is " + quoted_value(text) + "; expected a job id (j42) or a sweep id (s7)");
}

grpc::Status to_grpc(const Status& status, const std::string& subject) {
  switch (status.code()) {
    case StatusCode::ok:
      return grpc::Status::OK;
    case StatusCode::invalid_argument:
      return invalid_argument(subject, status.message());
    case StatusCode::not_found:
      return not_found(subject.starts_with('s') ? "sweep" : "job", subject, status.message());
    case StatusCode::failed_precondition:
      return failed_precondition("STATE", subject, status.message());
    case StatusCode::aborted: {
      google::rpc::PreconditionFailure detail;
      auto* violation = detail.add_violations();
      violation->set_type("ATTEMPT");
      violation->set_subject(subject);
      violation->set_description(clipped(status.message(), kMaxMessageBytes));
      return with_detail(grpc::StatusCode::ABORTED, status.message(), detail);
    }
    case StatusCode::cancelled:
      return grpc::Status::CANCELLED;
    case StatusCode::internal:
      break;
  }
  return internal_error(status.message());
}

}  // namespace pipeflow::server
