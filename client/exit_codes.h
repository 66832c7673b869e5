#pragma once
// The client's exit codes: one per kind of failure a script may want to tell apart.
#include <grpcpp/support/status_code_enum.h>

namespace pipeflow::client {

enum class ExitCode : int {
  ok = 0,
  other = 1,                // anything not listed below
  bad_input = 2,            // usage, an unreadable or invalid local file, INVALID_ARGUMENT, OUT_OF_RANGE
  not_found = 3,            // NOT_FOUND: no such job or sweep
  failed_precondition = 4,  // FAILED_PRECONDITION: e.g. retrying a running job, a result not there yet
  unreachable = 5,          // UNAVAILABLE, DEADLINE_EXCEEDED
  unauthorized = 6,         // UNAUTHENTICATED, PERMISSION_DENIED
  resource_exhausted = 7,   // RESOURCE_EXHAUSTED: e.g. a sweep of too many points
  jobs_unsuccessful = 8,    // watch: everything finished, but not every job succeeded
};

ExitCode exit_code_for(grpc::StatusCode code);

// The table of exit codes, for the --help footer.
extern const char* const kExitCodesHelp;

}  // namespace pipeflow::client
