#include "rpc_status.h"

#include <atomic>
#include <iomanip>
#include <iostream>
#include <random>
#include <sstream>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace pipeflow::server {
namespace {

grpc::Status with_detail(grpc::StatusCode code, const std::string& message, const google::protobuf::Message& detail) {
  google::rpc::Status status;
  status.set_code(code);
  status.set_message(message);
  status.add_details()->PackFrom(detail);
  return grpc::Status(code, message, status.SerializeAsString());
}

}  // namespace

grpc::Status invalid_argument(const std::vector<scene::SceneProblem>& problems, const std::string& prefix) {
  google::rpc::BadRequest detail;
  std::string message;
  for (const scene::SceneProblem& problem : problems) {
    auto* violation = detail.add_field_violations();
    violation->set_field(prefix + problem.field);
    violation->set_description(problem.message);
    message += (message.empty() ? "" : "; ") + violation->field() + ": " + problem.message;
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
  detail.set_description(message);
  return with_detail(grpc::StatusCode::NOT_FOUND, message, detail);
}

grpc::Status failed_precondition(const std::string& type, const std::string& subject, const std::string& message) {
  google::rpc::PreconditionFailure detail;
  auto* violation = detail.add_violations();
  violation->set_type(type);
  violation->set_subject(subject);
  violation->set_description(message);
  return with_detail(grpc::StatusCode::FAILED_PRECONDITION, message, detail);
}

grpc::Status resource_exhausted(const std::string& subject, const std::string& message) {
  google::rpc::QuotaFailure detail;
  auto* violation = detail.add_violations();
  violation->set_subject(subject);
  violation->set_description(message);
  return with_detail(grpc::StatusCode::RESOURCE_EXHAUSTED, message, detail);
}

grpc::Status internal_error(const std::string& message) {
  // The message names SQL, paths and system errors: for the server's log, not for whoever called.
  static std::atomic<std::uint32_t> count{0};
  static const std::uint32_t origin = std::random_device()();
  std::ostringstream id;
  id << 'E' << std::hex << std::setw(8) << std::setfill('0') << (origin + count++);
  std::cerr << "pipeflow-server: internal error " << id.str() << ": " << message << '\n';
  return grpc::Status(grpc::StatusCode::INTERNAL,
                      "internal error " + id.str() + " (the server's log says what went wrong)");
}

grpc::Status unauthenticated(const std::string& message) {
  return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, message);
}

grpc::Status permission_denied(const std::string& message) {
  return grpc::Status(grpc::StatusCode::PERMISSION_DENIED, message);
}

std::variant<JobId, grpc::Status> job_id_field(const std::string& text, const std::string& field) {
  if (const auto job = parse_job_id(text)) return *job;
  return invalid_argument(field, "is '" + text + "'; expected a job id (j42)");
}

std::variant<SweepId, grpc::Status> sweep_id_field(const std::string& text, const std::string& field) {
  if (const auto sweep = parse_sweep_id(text)) return *sweep;
  return invalid_argument(field, "is '" + text + "'; expected a sweep id (s7)");
}

std::variant<std::variant<JobId, SweepId>, grpc::Status> job_or_sweep_id_field(const std::string& text,
                                                                               const std::string& field) {
  if (const auto job = parse_job_id(text)) return std::variant<JobId, SweepId>(*job);
  if (const auto sweep = parse_sweep_id(text)) return std::variant<JobId, SweepId>(*sweep);
  return invalid_argument(field, "is '" + text + "'; expected a job id (j42) or a sweep id (s7)");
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
      violation->set_description(status.message());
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
