#include "exit_codes.h"

namespace pipeflow::client {

ExitCode exit_code_for(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return ExitCode::ok;
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::OUT_OF_RANGE:
      return ExitCode::bad_input;
    case grpc::StatusCode::NOT_FOUND:
      return ExitCode::not_found;
    case grpc::StatusCode::FAILED_PRECONDITION:
      return ExitCode::failed_precondition;
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return ExitCode::unreachable;
    case grpc::StatusCode::UNAUTHENTICATED:
    case grpc::StatusCode::PERMISSION_DENIED:
      return ExitCode::unauthorized;
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return ExitCode::resource_exhausted;
    default:
      return ExitCode::other;
  }
}

const char* const kExitCodesHelp =
    "Exit codes:\n"
    "  0  success\n"
    "  1  any other error\n"
    "  2  bad input: usage, an unreadable or invalid local file, INVALID_ARGUMENT, OUT_OF_RANGE\n"
    "  3  NOT_FOUND: no such job or sweep\n"
    "  4  FAILED_PRECONDITION: not allowed in the job's state (e.g. no result yet)\n"
    "  5  server unreachable: UNAVAILABLE, DEADLINE_EXCEEDED (also watch --for running out)\n"
    "  6  UNAUTHENTICATED, PERMISSION_DENIED: a missing or wrong token\n"
    "  7  RESOURCE_EXHAUSTED: e.g. a sweep of too many points\n"
    "  8  watch: everything finished, but some job failed or was cancelled";

}  // namespace pipeflow::client
