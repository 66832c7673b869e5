#include "serve_command.h"

#include <sys/prctl.h>
#include <unistd.h>

#include <csignal>
#include <iostream>
#include <memory>
#include <thread>

#include "identity/code_identity.h"
#include "job_attempt.h"
#include "service_connection.h"

namespace pipeflow::worker {
namespace {

constexpr auto kClaimTimeout = std::chrono::seconds(35);  // the server answers within 30 s

struct ServeOptions {
  ConnectionOptions connection;
  int threads = 1;
  pid_t parent = 0;  // exit with this process (a server's local worker)
};

std::string worker_id() {
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  return std::string(host) + ":" + std::to_string(getpid());
}

// One job at a time, claimed and run on this thread, until the server refuses this worker for good.
void run_jobs(ServiceConnection& connection, const std::string& id, const std::filesystem::path& work_dir) {
  v1::ClaimRequest request;
  request.set_worker_id(id);
  request.set_code_version(std::string(code_identity()));
  request.set_threads(1);
  bool reported_unreachable = false;
  for (auto pause = std::chrono::seconds(1);;) {
    v1::ClaimResponse response;
    const grpc::Status status = connection.worker().Claim(connection.context(kClaimTimeout).get(), request, &response);
    if (!status.ok()) {
      if (!is_transient(status))
        throw std::runtime_error("the server refuses this worker: " + status.error_message());
      if (!reported_unreachable) std::cerr << "cannot reach " << connection.address() << " (" << status.error_message()
                                           << "); trying again until it answers" << std::endl;
      reported_unreachable = true;
      std::this_thread::sleep_for(pause);
      pause = std::min(pause * 2, std::chrono::seconds(10));
      continue;
    }
    if (reported_unreachable) std::cerr << "reached " << connection.address() << " again" << std::endl;
    reported_unreachable = false;
    pause = std::chrono::seconds(1);
    if (response.has_assignment()) JobAttempt(connection, response.assignment(), work_dir, std::cerr).execute();
  }
}

void serve(const ServeOptions& options) {
  if (options.parent != 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != options.parent) return;  // the parent is already gone
  }
  ServiceConnection connection(options.connection);
  const std::string id = worker_id();
  const std::filesystem::path work_dir =
      std::filesystem::temp_directory_path() / ("pipeflow-worker-" + std::to_string(getpid()));
  std::cerr << "pipeflow-worker " << id << ": serving " << options.connection.address << " with " << options.threads
            << (options.threads == 1 ? " thread" : " threads") << std::endl;
  std::vector<std::thread> threads;
  std::exception_ptr refused;
  std::mutex refused_mutex;
  for (int i = 0; i < options.threads; ++i) {
    threads.emplace_back([&] {
      try {
        run_jobs(connection, id, work_dir);
      } catch (...) {
        std::lock_guard lock(refused_mutex);
        refused = std::current_exception();
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  std::filesystem::remove_all(work_dir);
  if (refused) std::rethrow_exception(refused);
}

}  // namespace

void add_serve_command(CLI::App& app) {
  auto options = std::make_shared<ServeOptions>();
  CLI::App* serve_command = app.add_subcommand("serve", "Pull jobs from a pipeflow-server and run them");
  serve_command->add_option("--server", options->connection.address, "The server's address, host:port")->required();
  serve_command->add_option("--threads", options->threads, "Jobs to run at once, each on one thread")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  serve_command->add_option("--tls-ca", options->connection.tls_ca_file, "PEM roots to verify a TLS server")
      ->check(CLI::ExistingFile);
  serve_command->add_option("--token-file", options->connection.token_file, "Shared secret the server asks for")
      ->check(CLI::ExistingFile);
  serve_command->add_option("--parent", options->parent, "Exit when this process does (set by pipeflow-server)")
      ->group("");
  serve_command->callback([options] { serve(*options); });
}

}  // namespace pipeflow::worker
