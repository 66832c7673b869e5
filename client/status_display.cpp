#include "status_display.h"

#include <algorithm>
#include <string>
#include <vector>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace pipeflow::client {

namespace {
// One line of a detail: what it is about (a field, a job) and what is wrong with it.
struct DetailLine {
  std::string label;
  std::string description;

  std::string text() const {
    if (label.empty()) return "  " + description;
    if (description.empty()) return "  " + label;
    return "  " + label + ": " + description;
  }
  // The server's message repeats its details (service.proto's header): a line the message already
  // says is not printed again under it.
  bool said_by(const std::string& message) const {
    return message.find(description.empty() ? label : description) != std::string::npos;
  }
};

// The lines of one detail; false when it is none of the types service.proto names.
bool append_detail(const google::protobuf::Any& detail, std::vector<DetailLine>& lines) {
  if (google::rpc::BadRequest bad_request; detail.UnpackTo(&bad_request)) {
    for (const auto& violation : bad_request.field_violations())
      lines.push_back({violation.field(), violation.description()});
  } else if (google::rpc::PreconditionFailure failure; detail.UnpackTo(&failure)) {
    for (const auto& violation : failure.violations())
      lines.push_back({violation.subject().empty() ? violation.type() : violation.subject(), violation.description()});
  } else if (google::rpc::QuotaFailure quota; detail.UnpackTo(&quota)) {
    for (const auto& violation : quota.violations()) lines.push_back({violation.subject(), violation.description()});
  } else if (google::rpc::ResourceInfo resource; detail.UnpackTo(&resource)) {
    std::string name = resource.resource_type();
    name += (name.empty() || resource.resource_name().empty() ? "" : " ") + resource.resource_name();
    lines.push_back({name, resource.description()});
  } else {
    return false;
  }
  return true;
}

std::vector<DetailLine> decoded_details(const std::string& error_details) {
  std::vector<DetailLine> lines;
  if (error_details.empty()) return lines;
  google::rpc::Status status;
  if (!status.ParseFromString(error_details)) {
    lines.push_back({"", "(error details that are not a google.rpc.Status, " + std::to_string(error_details.size()) +
                             " bytes)"});
    return lines;
  }
  for (const google::protobuf::Any& detail : status.details())
    if (!append_detail(detail, lines)) lines.push_back({"", "(a detail of type " + detail.type_url() + ")"});
  return lines;
}
}  // namespace

std::string_view code_name(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return "OK";
    case grpc::StatusCode::CANCELLED:
      return "CANCELLED";
    case grpc::StatusCode::UNKNOWN:
      return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND:
      return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS:
      return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED:
      return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION:
      return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED:
      return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE:
      return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED:
      return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL:
      return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE:
      return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS:
      return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED:
      return "UNAUTHENTICATED";
    default:
      return "UNKNOWN_CODE";
  }
}

void print_status(std::ostream& out, const grpc::Status& status) {
  std::string message = status.error_message();
  if (google::rpc::Status details; message.empty() && details.ParseFromString(status.error_details()))
    message = details.message();
  const std::vector<DetailLine> details = decoded_details(status.error_details());
  const bool all_said = std::ranges::all_of(details, [&](const DetailLine& d) { return d.said_by(message); });
  // Several problems that the message joins on one line read better one per line, without the message.
  if (all_said && details.size() > 1) {
    out << "pipeflow: " << code_name(status.error_code()) << ":\n";
    for (const DetailLine& detail : details) out << detail.text() << '\n';
    return;
  }
  out << "pipeflow: " << code_name(status.error_code()) << ": " << message << '\n';
  for (const DetailLine& detail : details)
    if (!detail.said_by(message)) out << detail.text() << '\n';
}

}  // namespace pipeflow::client
