#pragma once
// The client's exit codes (the list the three programs share, common/exit_codes.h): which code each
// gRPC status gives, and the table for --help.
#include <grpcpp/support/status_code_enum.h>

#include "common/exit_codes.h"

namespace pipeflow::client {

ExitCode exit_code_for(grpc::StatusCode code);

// The table of exit codes, for the --help footer.
extern const char* const kExitCodesHelp;

}  // namespace pipeflow::client
