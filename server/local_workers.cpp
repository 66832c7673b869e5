#include "local_workers.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

extern char** environ;

namespace pipeflow::server {

LocalWorkers::LocalWorkers(LocalWorkerOptions options) : options_(std::move(options)), slots_(options_.count) {
  std::filesystem::create_directories(options_.log_dir);
  for (int i = 0; i < options_.count; ++i) start(i);
  supervisor_ = std::thread([this] { supervise(); });
}

LocalWorkers::~LocalWorkers() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  stop_.notify_all();
  supervisor_.join();
  for (const Slot& slot : slots_)
    if (slot.pid > 0) ::kill(slot.pid, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  for (Slot& slot : slots_) {
    while (slot.pid > 0) {
      if (::waitpid(slot.pid, nullptr, WNOHANG) != 0) {
        slot.pid = -1;
      } else if (std::chrono::steady_clock::now() > deadline) {
        ::kill(slot.pid, SIGKILL);
        ::waitpid(slot.pid, nullptr, 0);
        slot.pid = -1;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
  }
}

// posix_spawn rather than fork: the server is multithreaded (gRPC), and a forked child of it may only
// call async-signal-safe functions before exec.
void LocalWorkers::start(int index) {
  Slot& slot = slots_[index];
  const std::string name = "worker-" + std::to_string(index + 1);
  const std::string log = (options_.log_dir / (name + ".log")).string();
  const std::string stderr_file = (options_.log_dir / (name + ".stderr")).string();
  std::vector<std::string> arguments{options_.program.string(), "serve", "--server", options_.server_address,
                                     "--threads", std::to_string(options_.threads), "--parent",
                                     std::to_string(::getpid()), "--log-file", log, "--log-file-size",
                                     std::to_string(options_.log_file_bytes), "--log-files",
                                     std::to_string(options_.log_files), "--log-level", options_.log_level};
  arguments.insert(arguments.end(), options_.extra_arguments.begin(), options_.extra_arguments.end());
  std::vector<char*> argv;
  for (std::string& argument : arguments) argv.push_back(argument.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, stderr_file.c_str(), O_WRONLY | O_CREAT | O_APPEND,
                                   0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  // The server blocks SIGINT and SIGTERM in all its threads (main waits for them); a worker must not
  // inherit that, or it could not be stopped, nor die with the server (--parent).
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK);
  pid_t pid = -1;
  const int error = ::posix_spawn(&pid, argv[0], &actions, &attributes, argv.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  slot.started = std::chrono::steady_clock::now();
  if (error != 0) {
    spdlog::error("cannot start {}: {}", argv[0], std::strerror(error));
    slot.pid = -1;
    slot.restart_at = slot.started + std::chrono::seconds(std::min(30, 1 << std::min(++slot.failures, 5)));
    return;
  }
  slot.pid = pid;
  spdlog::info("local worker {} is process {} (log {})", index + 1, pid, log);
}

void LocalWorkers::supervise() {
  std::unique_lock lock(mutex_);
  while (!stop_.wait_for(lock, std::chrono::milliseconds(500), [this] { return stopping_; })) {
    const auto now = std::chrono::steady_clock::now();
    for (int i = 0; i < options_.count; ++i) {
      Slot& slot = slots_[i];
      int status = 0;
      if (slot.pid > 0 && ::waitpid(slot.pid, &status, WNOHANG) == slot.pid) {
        spdlog::warn("local worker {} (process {}) {}; restarting it", i + 1, slot.pid,
                     WIFSIGNALED(status) ? "was killed by signal " + std::to_string(WTERMSIG(status))
                                         : "exited with status " + std::to_string(WEXITSTATUS(status)));
        slot.pid = -1;
        // A worker that keeps dying at once waits longer each time: 1, 2, 4 ... 30 s.
        slot.failures = now - slot.started < std::chrono::seconds(10) ? slot.failures + 1 : 0;
        slot.restart_at = now + (slot.failures == 0 ? std::chrono::seconds(0)
                                                    : std::chrono::seconds(std::min(30, 1 << (slot.failures - 1))));
      }
      if (slot.pid < 0 && now >= slot.restart_at) start(i);
    }
  }
}

}  // namespace pipeflow::server
