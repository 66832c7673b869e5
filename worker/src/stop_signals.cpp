#include "stop_signals.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdint>
#include <ctime>

namespace pipeflow::worker {
namespace {

std::atomic<bool> stop{false};
std::atomic<std::int64_t> first_signal_ns{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<std::int64_t>::is_always_lock_free,
              "set from a signal handler");
// Slurm's time limit sends TERM, CONT and TERM again within milliseconds: a repeat that soon is the
// same request, and only a later one means "now".
constexpr std::int64_t kRepeatWithinNs = 1'000'000'000;

std::int64_t monotonic_ns() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);  // async-signal-safe
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

void on_stop_signal(int signal) {
  const std::int64_t now = monotonic_ns();
  std::int64_t unset = 0;
  first_signal_ns.compare_exchange_strong(unset, now);  // the first signal's time, set once
  if (stop.exchange(true)) {
    if (now - first_signal_ns.load() >= kRepeatWithinNs) _exit(128 + signal);
    return;
  }
  constexpr char kNote[] =
      "\npipeflow-worker: stopping at the next pause point, state saved (again, a second later: exit now)\n";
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
