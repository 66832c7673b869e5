#include "stop_signals.h"

#include <unistd.h>

#include <atomic>
#include <csignal>

namespace pipeflow::worker {
namespace {

std::atomic<bool> stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

void on_stop_signal(int signal) {
  if (stop.exchange(true)) _exit(128 + signal);
  constexpr char kNote[] = "\npipeflow-worker: stopping at the next pause point, state saved (again: exit now)\n";
  (void)!write(STDERR_FILENO, kNote, sizeof kNote - 1);
}

}  // namespace

void install_stop_signals() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
}

bool stop_requested() { return stop.load(); }

}  // namespace pipeflow::worker
