#pragma once
// Printing a failed call for people: its code, its message and every detail the server attached (a
// google.rpc.Status serialized in grpc::Status::error_details, see service.proto).
#include <grpcpp/support/status.h>

#include <ostream>
#include <string_view>

namespace pipeflow::client {

// The code's name as gRPC spells it: "INVALID_ARGUMENT".
std::string_view code_name(grpc::StatusCode code);

// Each problem once: "pipeflow: CODE: message", then the detail lines the message does not already say,
// each indented by two spaces ("  field: description"); details that cannot be decoded get a line
// saying so. Several details that the message only joins on one line are printed one per line instead
// of it.
void print_status(std::ostream& out, const grpc::Status& status);

}  // namespace pipeflow::client
