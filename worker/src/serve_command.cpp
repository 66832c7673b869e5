#include "serve_command.h"

#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <thread>

#include "common/command_line.h"
#include "identity/code_identity.h"
#include "job_attempt.h"
#include "local_run.h"
#include "logging/logging.h"
#include "service_connection.h"
#include "stop_signals.h"

namespace pipeflow::worker {
namespace {

constexpr auto kClaimTimeout = std::chrono::seconds(35);  // the server answers within 30 s

struct ServeOptions {
  ConnectionOptions connection;
  int threads = 1;
  int threads_per_job = 1;               // threads / threads_per_job jobs run at once
  std::optional<double> exit_when_idle;  // s
  std::optional<std::int64_t> max_jobs;
  double checkpoint_interval = 300;      // s
  pid_t parent = 0;  // exit with this process (a server's local worker)
  std::string log_level = logging::kDefaultLevel;
  logging::RotatingFile log_file;  // no path: stderr
};

constexpr std::string_view kWorkDirPrefix = "pipeflow-worker-";

// The work directories (run files, checkpoints, partial files) that workers killed before their exit
// left in `temp_dir`: those named after a process that is not a running pipeflow-worker.
void remove_dead_workers_directories(const std::filesystem::path& temp_dir) {
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(temp_dir, error)) {
    const std::string name = entry.path().filename().string();
    if (!name.starts_with(kWorkDirPrefix) || !entry.is_directory(error)) continue;
    const std::string pid = name.substr(kWorkDirPrefix.size());
    if (pid.empty() || !std::all_of(pid.begin(), pid.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
    std::ifstream comm("/proc/" + pid + "/comm");
    std::string program;
    std::getline(comm, program);
    if (program == "pipeflow-worker") continue;
    std::filesystem::remove_all(entry.path(), error);
  }
}

std::string worker_id() {
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  return std::string(host) + ":" + std::to_string(getpid());
}

// What the job threads share: the budget of jobs, and the claims in flight, which a stop signal cancels
// so that a worker waiting for work stops at once.
class Serving {
 public:
  explicit Serving(const ServeOptions& options) : options_(options) {}

  // Whether to claim another job, reserving it from the budget; a claim that brought none gives it back.
  bool take_job() {
    if (stopping()) return false;
    if (!options_.max_jobs) return true;
    if (jobs_taken_.fetch_add(1) < *options_.max_jobs) return true;
    jobs_taken_.fetch_sub(1);
    return false;
  }
  void give_back_job() {
    if (options_.max_jobs) jobs_taken_.fetch_sub(1);
  }
  bool stopping() const { return stop_requested() || stopped_.load(); }
  // A job was handed back: this worker claims no more.
  void stop() { stopped_ = true; }

  std::unique_ptr<grpc::ClientContext> claim_context(ServiceConnection& connection, std::chrono::milliseconds timeout) {
    std::lock_guard lock(mutex_);
    auto context = connection.context(timeout);
    claims_.insert(context.get());
    return context;
  }
  void claim_done(grpc::ClientContext* context) {
    std::lock_guard lock(mutex_);
    claims_.erase(context);
  }
  void cancel_claims() {
    std::lock_guard lock(mutex_);
    for (grpc::ClientContext* context : claims_) context->TryCancel();
  }

 private:
  const ServeOptions& options_;
  std::atomic<std::int64_t> jobs_taken_{0};
  std::atomic<bool> stopped_{false};
  std::mutex mutex_;
  std::set<grpc::ClientContext*> claims_;
};

// Jobs claimed and run on this thread, one at a time, until a stop signal, the job budget, the idle limit
// or the server refusing this worker for good.
void run_jobs(ServiceConnection& connection, const std::string& id, const std::filesystem::path& work_dir,
              const ServeOptions& options, Serving& serving) {
  v1::ClaimRequest request;
  request.set_worker_id(id);
  request.set_code_version(std::string(code_identity()));
  request.set_threads(options.threads_per_job);
  bool reported_unreachable = false;
  auto idle_since = std::chrono::steady_clock::now();
  const auto idle_limit = std::chrono::duration<double>(options.exit_when_idle.value_or(0));
  for (auto pause = std::chrono::seconds(1); serving.take_job();) {
    v1::ClaimResponse response;
    // An idle worker's claim waits no longer than its idle time has left (the server answers just before).
    auto timeout = std::chrono::duration_cast<std::chrono::milliseconds>(kClaimTimeout);
    if (options.exit_when_idle) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          idle_limit - (std::chrono::steady_clock::now() - idle_since) + std::chrono::seconds(1));
      timeout = std::clamp(left, std::chrono::milliseconds(1500), timeout);
    }
    auto context = serving.claim_context(connection, timeout);
    const grpc::Status status = connection.worker().Claim(context.get(), request, &response);
    serving.claim_done(context.get());
    if (serving.stopping()) return;  // a claim answered after the signal is left to its lease
    if (!status.ok()) {
      if (!is_transient(status))
        throw std::runtime_error("the server refuses this worker: " + status.error_message());
      if (!reported_unreachable)
        spdlog::warn("cannot reach {} ({}); trying again until it answers", connection.address(),
                     status.error_message());
      reported_unreachable = true;
      std::this_thread::sleep_for(pause);
      pause = std::min(pause * 2, std::chrono::seconds(10));
    } else {
      if (reported_unreachable) spdlog::info("reached {} again", connection.address());
      reported_unreachable = false;
      pause = std::chrono::seconds(1);
      if (response.has_assignment()) {
        const auto interval = std::chrono::seconds(std::llround(options.checkpoint_interval));
        if (!JobAttempt(connection, response.assignment(), work_dir, interval, options.threads_per_job).execute()) {
          serving.stop();
          return;
        }
        idle_since = std::chrono::steady_clock::now();
        continue;
      }
    }
    serving.give_back_job();
    if (options.exit_when_idle && std::chrono::steady_clock::now() - idle_since >= idle_limit) {
      spdlog::info("idle for {} s, exiting", *options.exit_when_idle);
      return;
    }
  }
}

void serve(const ServeOptions& options) {
  const std::string id = worker_id();
  logging::setup_logging("pipeflow-worker " + id, options.log_level,
                         options.log_file.path.empty() ? std::nullopt : std::optional(options.log_file));
  if (options.parent != 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != options.parent) return;  // the parent is already gone
  }
  if (options.connection.address.empty())
    throw CLI::RequiredError("--server ADDRESS (or the environment variable PIPEFLOW_SERVER)");
  if (options.threads % options.threads_per_job != 0)
    throw CLI::ValidationError("--threads-per-job", std::to_string(options.threads_per_job) +
                                                        " does not divide --threads " + std::to_string(options.threads));
  install_stop_signals();
  ServiceConnection connection(options.connection);
  const std::filesystem::path temp_dir = std::filesystem::temp_directory_path();
  remove_dead_workers_directories(temp_dir);
  const std::filesystem::path work_dir = temp_dir / (std::string(kWorkDirPrefix) + std::to_string(getpid()));
  const int jobs_at_once = options.threads / options.threads_per_job;
  spdlog::info("serving {} with {} {}, {} {} at once (code {})", options.connection.address, options.threads,
               options.threads == 1 ? "thread" : "threads", jobs_at_once, jobs_at_once == 1 ? "job" : "jobs",
               code_identity());
  Serving serving(options);
  std::vector<std::thread> threads;
  std::exception_ptr refused;
  std::mutex refused_mutex;
  for (int i = 0; i < jobs_at_once; ++i) {
    threads.emplace_back([&] {
      try {
        run_jobs(connection, id, work_dir, options, serving);
      } catch (...) {
        std::lock_guard lock(refused_mutex);
        refused = std::current_exception();
      }
    });
  }
  // A stop signal cancels the claims that wait for work; running jobs stop at their next pause point.
  std::atomic<bool> all_done{false};
  std::thread stopper([&] {
    while (!all_done && !stop_requested()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (stop_requested()) serving.cancel_claims();
  });
  for (std::thread& thread : threads) thread.join();
  all_done = true;
  stopper.join();
  std::filesystem::remove_all(work_dir);
  if (refused) std::rethrow_exception(refused);
  if (stop_requested()) spdlog::info("stopped by a signal");
}

}  // namespace

void add_serve_command(CLI::App& app) {
  auto options = std::make_shared<ServeOptions>();
  CLI::App* serve_command = app.add_subcommand(
      "serve", "Pull jobs from a pipeflow-server and run them. SIGTERM or SIGINT: stop claiming, checkpoint the "
               "running jobs at their next pause point, hand them back to the queue and exit 0 (a second signal: "
               "exit at once)");
  serve_command
      ->add_option("--server", options->connection.address,
                   "The server's address, HOST:PORT, [IPV6]:PORT or unix:PATH; a HOST alone means port " +
                       std::to_string(kDefaultServerPort))
      ->envname("PIPEFLOW_SERVER")
      ->transform(server_address_check(PortZero::refused, "PIPEFLOW_SERVER"));
  serve_command->add_option("--threads", options->threads,
                            "Threads to use: --threads / --threads-per-job jobs run at once")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  serve_command->add_option("--threads-per-job", options->threads_per_job,
                            "Threads each job runs on (a divisor of --threads); the result is the same to the bit "
                            "for any number")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  serve_command->add_option("--exit-when-idle", options->exit_when_idle,
                            "Exit 0 after this many seconds with nothing to claim (a batch job's worker)")
      ->check(CLI::NonNegativeNumber);
  serve_command->add_option("--max-jobs", options->max_jobs, "Exit 0 after running this many jobs")
      ->check(CLI::PositiveNumber);
  serve_command->add_option("--checkpoint-interval", options->checkpoint_interval,
                            "Seconds of wall time between checkpoints of a running job, uploaded to the server so "
                            "that a lost worker costs at most this much work (0: only when stopped by a signal)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  serve_command->add_option("--tls-ca", options->connection.tls_ca_file, "PEM roots to verify a TLS server")
      ->check(CLI::ExistingFile);
  serve_command->add_option("--token-file", options->connection.token_file, "Shared secret the server asks for")
      ->check(CLI::ExistingFile);
  serve_command->add_option("--parent", options->parent, "Exit when this process does (set by pipeflow-server)")
      ->group("");
  serve_command->add_option("--log-level", options->log_level, "Lines to log, this level and above")
      ->check(CLI::IsMember(logging::kLevelNames))
      ->capture_default_str();
  serve_command->add_option("--log-file", options->log_file.path,
                            "Log to this file, rotated by size, instead of stderr (a server's local worker)");
  serve_command->add_option("--log-file-size", options->log_file.max_bytes,
                            "Bytes the log file may reach before it rotates (suffixes: KiB, MiB)")
      ->transform(CLI::AsSizeValue(false))
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 40))
      ->capture_default_str();
  serve_command->add_option("--log-files", options->log_file.max_files,
                            "Files of the log kept, the current one among them: FILE, then FILE.1 ... (before "
                            "the extension: worker-1.1.log)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000}))
      ->capture_default_str();
  serve_command->callback([options] { serve(*options); });
}

}  // namespace pipeflow::worker
