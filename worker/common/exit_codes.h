#pragma once
// The exit codes of pipeflow-server, pipeflow-worker and pipeflow, in one list so that a script reads
// the three alike: 0 success, 1 any other failure, 2 bad input. The codes from 3 up tell apart the
// failures of one program and mean something in that program only: the worker's 3 is not the client's.
namespace pipeflow {

enum class ExitCode : int {
  ok = 0,
  other = 1,      // anything not listed below; for pipeflow-server, that it cannot start
  bad_input = 2,  // usage (options, arguments), or an input that is invalid or unreadable: a scene,
                  // sweep, token or certificate file; for the client also INVALID_ARGUMENT, OUT_OF_RANGE

  // pipeflow-worker
  unstable = 3,     // the run became numerically unstable
  interrupted = 4,  // run: stopped by a signal or --stop-at, its state saved for --resume

  // pipeflow: what the server answered, or how a command ended
  not_found = 3,            // NOT_FOUND: no such job or sweep
  failed_precondition = 4,  // FAILED_PRECONDITION: e.g. retrying a running job, a result not there yet
  unreachable = 5,          // UNAVAILABLE, DEADLINE_EXCEEDED
  unauthorized = 6,         // UNAUTHENTICATED, PERMISSION_DENIED
  resource_exhausted = 7,   // RESOURCE_EXHAUSTED: e.g. a sweep of too many points
  jobs_unsuccessful = 8,    // watch: everything finished, but not every job succeeded
};

// What main returns.
constexpr int exit_status(ExitCode code) { return static_cast<int>(code); }

}  // namespace pipeflow
