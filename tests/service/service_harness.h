#pragma once
// Real pipeflow-server and pipeflow-worker processes on loopback for the service tests: started as
// children that die with the test, killed with any signal, their output in log files of the test's scratch directory.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "pipeflow/v1/service.grpc.pb.h"
#include "support/test_support.h"

namespace pipeflow::testing {

// A child process; killed (SIGKILL) when it goes out of scope still running.
class Process {
 public:
  Process(std::vector<std::string> arguments, const std::filesystem::path& log) {
    std::vector<char*> argv;
    for (std::string& argument : arguments) argv.push_back(argument.data());
    argv.push_back(nullptr);
    const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (log_fd < 0) throw std::runtime_error("cannot open " + log.string());
    // fork rather than posix_spawn, to ask for SIGKILL when the test dies (a crash or a timeout must not
    // leave servers behind); the child makes only async-signal-safe calls before exec.
    pid_ = ::fork();
    if (pid_ == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      ::dup2(log_fd, STDOUT_FILENO);
      ::dup2(log_fd, STDERR_FILENO);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(log_fd);
    if (pid_ < 0) throw std::runtime_error("cannot start " + arguments[0]);
  }
  ~Process() {
    if (pid_ > 0) kill(SIGKILL);
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  // Sends the signal and waits for the process to end; returns its wait status.
  int kill(int signal) {
    ::kill(pid_, signal);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return status;
  }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
};

// Polls `done` every 50 ms until it holds or `timeout` passes; returns whether it held.
inline bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return true;
}

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A pipeflow-server on a free loopback port over a data directory. Restarting keeps the port.
class Server {
 public:
  Server(std::filesystem::path data_dir, std::vector<std::string> options = {})
      : data_dir_(std::move(data_dir)), options_(std::move(options)) {
    start("127.0.0.1:0");
  }

  void start(const std::string& listen) {
    std::filesystem::remove(data_dir_ / "server.address");
    std::vector<std::string> arguments{PIPEFLOW_SERVER, "--data", data_dir_.string(), "--listen", listen};
    arguments.insert(arguments.end(), options_.begin(), options_.end());
    std::filesystem::create_directories(data_dir_);
    process_.emplace(arguments, data_dir_ / "server.log");
    const bool listening = wait_until([&] { return std::filesystem::exists(data_dir_ / "server.address"); },
                                      std::chrono::seconds(20));
    if (!listening) throw std::runtime_error("pipeflow-server did not start:\n" + read_text(data_dir_ / "server.log"));
    std::string address = read_text(data_dir_ / "server.address");
    address_ = address.substr(0, address.find('\n'));
  }
  // kill -9, then a new server on the same port.
  void kill_and_restart() {
    process_->kill(SIGKILL);
    start(address_);
  }
  int stop(int signal = SIGTERM) { return process_->kill(signal); }

  const std::string& address() const { return address_; }
  const std::filesystem::path& data_dir() const { return data_dir_; }
  pid_t pid() const { return process_->pid(); }
  std::unique_ptr<v1::Pipeflow::Stub> client() const {
    return v1::Pipeflow::NewStub(grpc::CreateChannel(address_, grpc::InsecureChannelCredentials()));
  }
  std::unique_ptr<v1::Worker::Stub> worker_client() const {
    return v1::Worker::NewStub(grpc::CreateChannel(address_, grpc::InsecureChannelCredentials()));
  }
  std::string log() const { return read_text(data_dir_ / "server.log"); }

 private:
  std::filesystem::path data_dir_;
  std::vector<std::string> options_;
  std::optional<Process> process_;
  std::string address_;
};

// pipeflow-worker serve against a server.
inline std::unique_ptr<Process> start_worker(const std::string& address, const std::filesystem::path& log,
                                             std::vector<std::string> options = {}) {
  std::vector<std::string> arguments{PIPEFLOW_WORKER, "serve", "--server", address};
  arguments.insert(arguments.end(), options.begin(), options.end());
  return std::make_unique<Process>(arguments, log);
}

// How a program run to its end by run_command ended and what it wrote.
struct CommandResult {
  int exit_code = -1;  // -1 when it did not exit (a signal, or killed by run_command's timeout)
  std::string out, err;
};

// Runs a program (arguments[0], a path) to its end and returns its exit code and output: stdout and
// stderr go to the files `capture`.stdout and `capture`.stderr, stdin is /dev/null. `environment`
// holds NAME=value entries that are added to this process's environment, replacing those of the same
// names. A program still running after `timeout` is killed.
inline CommandResult run_command(const std::vector<std::string>& arguments, const std::filesystem::path& capture,
                                 const std::vector<std::string>& environment = {},
                                 std::chrono::seconds timeout = std::chrono::seconds(120)) {
  std::vector<std::string> arguments_copy = arguments, variables = environment;
  for (char** variable = environ; *variable != nullptr; ++variable) {
    const std::string entry = *variable;
    const std::string name = entry.substr(0, entry.find('=') + 1);
    bool overridden = false;
    for (const std::string& added : environment) overridden = overridden || added.starts_with(name);
    if (!overridden) variables.push_back(entry);
  }
  std::vector<char*> argv, envp;
  for (std::string& argument : arguments_copy) argv.push_back(argument.data());
  for (std::string& variable : variables) envp.push_back(variable.data());
  argv.push_back(nullptr);
  envp.push_back(nullptr);
  const std::string out_path = capture.string() + ".stdout", err_path = capture.string() + ".stderr";
  const int in_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  const int out_fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int err_fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (in_fd < 0 || out_fd < 0 || err_fd < 0) throw std::runtime_error("cannot open " + capture.string() + ".*");
  const pid_t pid = ::fork();  // as in Process: the child dies with the test
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    ::dup2(in_fd, STDIN_FILENO);
    ::dup2(out_fd, STDOUT_FILENO);
    ::dup2(err_fd, STDERR_FILENO);
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  ::close(in_fd);
  ::close(out_fd);
  ::close(err_fd);
  if (pid < 0) throw std::runtime_error("cannot start " + arguments[0]);

  int status = 0;
  const bool exited = wait_until([&] { return ::waitpid(pid, &status, WNOHANG) == pid; }, timeout);
  if (!exited) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
  }
  CommandResult result;
  result.exit_code = exited && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = read_text(out_path);
  result.err = read_text(err_path);
  if (!exited) result.err += "\n(killed: still running after " + std::to_string(timeout.count()) + " s)\n";
  return result;
}

// The pipeflow command against one server, given as PIPEFLOW_SERVER; each call's output is kept in the
// scratch directory (pipeflow-N.stdout, pipeflow-N.stderr).
class Cli {
 public:
  Cli(const ScratchDir& dir, std::string server) : dir_(dir), server_(std::move(server)) {}

  CommandResult operator()(std::vector<std::string> arguments) {
    arguments.insert(arguments.begin(), PIPEFLOW_CLIENT);
    return run_command(arguments, dir_ / ("pipeflow-" + std::to_string(++calls_)), {"PIPEFLOW_SERVER=" + server_});
  }

 private:
  const ScratchDir& dir_;
  std::string server_;
  int calls_ = 0;
};

// A context with a deadline, for unary calls.
inline std::unique_ptr<grpc::ClientContext> context(std::chrono::seconds timeout = std::chrono::seconds(20)) {
  auto context = std::make_unique<grpc::ClientContext>();
  context->set_deadline(std::chrono::system_clock::now() + timeout);
  return context;
}

}  // namespace pipeflow::testing
