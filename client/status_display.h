#pragma once
// Printing a failed call for people: its code, its message and every detail the server attached (a
// google.rpc.Status serialized in grpc::Status::error_details, see service.proto).
#include <grpcpp/support/status.h>

#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace pipeflow::client {

// The code's name as gRPC spells it: "INVALID_ARGUMENT".
std::string_view code_name(grpc::StatusCode code);

// One line per detail, each indented by two spaces ("  field: description"); none when
// error_details is empty. Details that cannot be decoded get a line saying so.
std::vector<std::string> detail_lines(const std::string& error_details);

// Each problem once: "pipeflow: CODE: message", then the detail lines the message does not already say.
// Several details that the message only joins on one line are printed one per line instead of it.
void print_status(std::ostream& out, const grpc::Status& status);

}  // namespace pipeflow::client
