#pragma once
// Worker processes on the server's own machine (pipeflow-server --local-workers N): started once the
// server listens, restarted when they exit (with a growing pause if they keep failing), and stopped with
// the server. Each dies with the server even when the server is killed (--parent).
#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace pipeflow::server {

struct LocalWorkerOptions {
  std::filesystem::path program;  // pipeflow-worker
  std::string server_address;     // where the workers connect
  int count = 0;
  int threads = 1;                   // jobs each worker runs at once
  // Each worker logs to log_dir/worker-N.log, rotated by size (pipeflow-worker serve --log-file), and
  // writes what it prints outside its log (a crash's last words) to worker-N.stderr, appended to.
  std::filesystem::path log_dir;
  std::string log_level;
  std::size_t log_file_bytes = 0;
  std::size_t log_files = 0;
  std::vector<std::string> extra_arguments;  // e.g. the token file
};

class LocalWorkers {
 public:
  explicit LocalWorkers(LocalWorkerOptions options);
  ~LocalWorkers();  // SIGTERM, and SIGKILL for a worker that has not exited after 10 s
  LocalWorkers(const LocalWorkers&) = delete;
  LocalWorkers& operator=(const LocalWorkers&) = delete;

 private:
  struct Slot {
    pid_t pid = -1;
    int failures = 0;  // quick exits in a row
    std::chrono::steady_clock::time_point started, restart_at;
  };
  void start(int index);
  void supervise();

  LocalWorkerOptions options_;
  std::vector<Slot> slots_;
  std::mutex mutex_;
  std::condition_variable stop_;
  bool stopping_ = false;
  std::thread supervisor_;
};

}  // namespace pipeflow::server
