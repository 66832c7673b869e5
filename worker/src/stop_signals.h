#pragma once
// SIGTERM and SIGINT ask the worker to stop at the run's next pause point, with its state saved (a
// batch system's preemption, Ctrl-C); a second one ends the process at once (exit 128 + signal), unless
// it comes within a second of the first (Slurm repeats its TERM within milliseconds).
namespace pipeflow::worker {

void install_stop_signals();
// The first stop signal has come.
bool stop_requested();

}  // namespace pipeflow::worker
