// pipeflow-server: owns a data directory (the SQLite job queue and the result files) and serves the
// Pipeflow and Worker services over gRPC, optionally with worker processes of its own and a read-only
// status page over HTTP (--http, status_page.h).
// Exit status (the list the three programs share, common/exit_codes.h): 0 after SIGINT/SIGTERM, 2 for
// bad options or an unreadable token or certificate file, 1 when it cannot start.
#include <CLI/CLI.hpp>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <optional>
#include <thread>

#include "access.h"
#include "common/command_line.h"
#include "common/exit_codes.h"
#include "common/text_file.h"
#include "common/token_file.h"
#include "coordinator.h"
#include "identity/code_identity.h"
#include "job_messages.h"
#include "local_workers.h"
#include "logging/logging.h"
#include "pipeflow_service.h"
#include "status_page.h"
#include "worker_service.h"

namespace {

using namespace pipeflow::server;
using pipeflow::ExitCode;
using pipeflow::exit_status;

struct ServerOptions {
  std::string data_dir;
  std::string listen = pipeflow::kDefaultServerAddress;
  std::string http;  // the status page's address; none: no page
  int local_workers = 0;
  int worker_threads = 1;
  std::string worker_program;  // default: pipeflow-worker next to this program
  std::string tls_cert, tls_key, token_file, worker_token_file;
  int lease_seconds = 20;
  int max_attempts = 3;
  int max_lost_workers = 10;
  int max_threads = 1024;
  std::size_t live_rows_per_job_mib = LiveRowLimits().bytes_per_job >> 20;
  std::size_t live_rows_total_mib = LiveRowLimits().bytes_total >> 20;
  std::uint64_t max_result_size = pipeflow::v1::limits::kDefaultResultFileBytes;
  std::string synchronous = "full";
  std::string log_level = pipeflow::logging::kDefaultLevel;  // of the server and its local workers
  std::size_t worker_log_bytes = pipeflow::logging::RotatingFile().max_bytes;
  std::size_t worker_log_files = pipeflow::logging::RotatingFile().max_files;
};

// Jobs queued under another code than this server's run only on workers of that code: say so once.
void report_jobs_of_other_code(Coordinator& coordinator) {
  const std::string& own = coordinator.options().code_version;
  const auto backlog = coordinator.with_store([](JobStore& store, Timestamp) { return store.backlog_by_code(); });
  if (!backlog.ok()) {
    spdlog::error("cannot count the queued jobs by code: {}", backlog.status().message());
    return;
  }
  for (const CodeBacklog& code : *backlog) {
    if (code.code_version == own || code.queued == 0) continue;
    spdlog::warn("{}, not this server's {}: only a pipeflow-worker of that code runs them", queued_jobs_text(code),
                 own);
  }
}

std::filesystem::path default_worker_program() {
  std::error_code error;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::filesystem::path("pipeflow-worker") : self.parent_path() / "pipeflow-worker";
}

// Says why `listen` cannot be served, with the exit status: a port in use is the caller's to change.
int cannot_listen(const std::string& listen) {
  const std::error_code reason = bind_error(listen);
  if (reason == std::errc::address_in_use) {
    spdlog::error("{} is in use (another pipeflow-server or program listens there)", listen);
    return exit_status(ExitCode::bad_input);
  }
  spdlog::error("cannot listen on {}{}", listen, reason ? ": " + reason.message() : "");
  return exit_status(ExitCode::other);
}

// DATA/NAME holds `address` (a port 0 given is the one picked), for scripts and tests.
void write_address_file(const std::string& data_dir, const std::string& name, const std::string& address) {
  pipeflow::write_file_whole(std::filesystem::path(data_dir) / name, address + '\n');
}

int serve(const ServerOptions& options) {
  const bool secure = !options.tls_cert.empty() || !options.tls_key.empty();
  if (!options.http.empty() &&
      (options.http.starts_with("unix:") || !port_number(split_listen_address(options.http)))) {
    spdlog::error("--http takes HOST:PORT (port 0 picks a free one), not {}", options.http);
    return exit_status(ExitCode::bad_input);
  }
  for (const std::string& listen : {options.listen, options.http}) {
    if (!listen.empty() && !is_loopback(listen) && (!secure || options.token_file.empty())) {
      spdlog::error("{} is not a loopback address: serving it needs --tls-cert, --tls-key and --token-file", listen);
      return exit_status(ExitCode::bad_input);
    }
  }
  if (!options.worker_token_file.empty() && options.token_file.empty()) {
    spdlog::error("--worker-token-file needs --token-file (without it every call is let in)");
    return exit_status(ExitCode::bad_input);
  }
  if (secure && (options.tls_cert.empty() || options.tls_key.empty())) {
    spdlog::error("TLS needs both --tls-cert and --tls-key");
    return exit_status(ExitCode::bad_input);
  }
  AccessControl access;
  std::shared_ptr<grpc::ServerCredentials> credentials = grpc::InsecureServerCredentials();
  try {
    if (!options.token_file.empty()) {
      access = AccessControl(pipeflow::read_token_file(options.token_file),
                             options.worker_token_file.empty()
                                 ? std::nullopt
                                 : std::optional(pipeflow::read_token_file(options.worker_token_file)));
    }
    if (secure) {
      grpc::SslServerCredentialsOptions ssl;
      ssl.pem_key_cert_pairs.push_back(
          {pipeflow::read_required_file(options.tls_key), pipeflow::read_required_file(options.tls_cert)});
      credentials = grpc::SslServerCredentials(ssl);
    }
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return exit_status(ExitCode::bad_input);
  }

  CoordinatorOptions coordinator_options;
  coordinator_options.data_dir = options.data_dir;
  coordinator_options.store.synchronous =
      options.synchronous == "normal" ? sqlite::Synchronous::normal : sqlite::Synchronous::full;
  coordinator_options.store.max_attempts = options.max_attempts;
  coordinator_options.store.max_lost_workers = options.max_lost_workers;
  coordinator_options.store.lost_workers_failure = lost_workers_failure(options.max_lost_workers);
  coordinator_options.lease = std::chrono::seconds(options.lease_seconds);
  coordinator_options.live_rows = {.bytes_per_job = options.live_rows_per_job_mib << 20,
                                   .bytes_total = options.live_rows_total_mib << 20};
  coordinator_options.max_result_bytes = options.max_result_size;
  coordinator_options.code_version = pipeflow::code_identity();
  coordinator_options.store.upgrade_version1 = version1_upgrade();
  auto coordinator = Coordinator::open(coordinator_options);
  if (!coordinator.ok()) {
    spdlog::error("{}", coordinator.status().message());
    return exit_status(ExitCode::other);
  }
  report_jobs_of_other_code(**coordinator);

  // Before the gRPC side, so that a status page that cannot start leaves no server half started.
  std::unique_ptr<StatusPage> status_page;
  if (!options.http.empty()) {
    try {
      const StatusPageOptions page{.listen = options.http, .tls_cert = options.tls_cert, .tls_key = options.tls_key};
      status_page = StatusPage::start(**coordinator, access, page);
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return exit_status(ExitCode::bad_input);
    }
    if (!status_page) return cannot_listen(options.http);
  }

  PipeflowService pipeflow_service(**coordinator, access);
  WorkerService worker_service(**coordinator, access);
  grpc::EnableDefaultHealthCheckService(true);
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(options.listen, credentials, &port);
  builder.RegisterService(&pipeflow_service);
  builder.RegisterService(&worker_service);
  // One server per port: with gRPC's default SO_REUSEPORT a second server would share it, and clients
  // would alternate between two data directories.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  // Each call being served holds a thread (a claim's long poll, a watch for as long as it streams):
  // beyond the cap, calls are refused with RESOURCE_EXHAUSTED instead of each taking one more.
  grpc::ResourceQuota quota("pipeflow-server");
  quota.SetMaxThreads(options.max_threads);
  builder.SetResourceQuota(quota);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || (port == 0 && !options.listen.starts_with("unix:"))) return cannot_listen(options.listen);
  for (const char* service : {"", "pipeflow.v1.Pipeflow", "pipeflow.v1.Worker"})
    server->GetHealthCheckService()->SetServingStatus(service, true);
  // The address actually bound (port 0 picks a free one), for scripts and tests.
  const std::string address =
      options.listen.starts_with("unix:") ? options.listen : with_bound_port(options.listen, port);
  write_address_file(options.data_dir, "server.address", address);
  spdlog::info("serving {} on {} (pipeflow {}, code {})", options.data_dir, address, pipeflow::release_version(),
               pipeflow::code_identity());
  if (status_page) {
    write_address_file(options.data_dir, "http.address", status_page->url());
    spdlog::info("status page on {}/", status_page->url());
  }

  std::optional<LocalWorkers> workers;
  if (options.local_workers > 0) {
    std::vector<std::string> extra;
    if (!options.token_file.empty()) extra = {"--token-file", options.token_file};
    if (secure) extra.insert(extra.end(), {"--tls-ca", options.tls_cert});
    workers.emplace(LocalWorkerOptions{
        .program = options.worker_program.empty() ? default_worker_program() : std::filesystem::path(options.worker_program),
        .server_address = address,
        .count = options.local_workers,
        .threads = options.worker_threads,
        .log_dir = std::filesystem::path(options.data_dir) / "logs",
        .log_level = options.log_level,
        .log_file_bytes = options.worker_log_bytes,
        .log_files = options.worker_log_files,
        .extra_arguments = extra});
  }

  // Signals were blocked before any thread started; wait for one here.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  int signal = 0;
  sigwait(&signals, &signal);
  spdlog::info("stopping (signal {})", signal);
  workers.reset();
  status_page.reset();
  // Calls still running after 5 s are cancelled; a handler that ignores that (a long validation) would
  // hold the shutdown forever, so the process ends after 10 s regardless: every write is a committed
  // transaction or none, and a result file without its row is not a result.
  std::thread watchdog([] {
    std::this_thread::sleep_for(std::chrono::seconds(10));
    spdlog::warn("calls still running after 10 s; exiting without them");
    std::_Exit(exit_status(ExitCode::ok));
  });
  watchdog.detach();
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(5));
  return exit_status(ExitCode::ok);
}

}  // namespace

int main(int argc, char** argv) {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);  // inherited by every thread; main waits for them
  // What the server writes (the database, results, checkpoints, logs) is for its owner only.
  ::umask(077);

  ServerOptions options;
  CLI::App app{"pipeflow-server: the pipeflow job queue and result store, served over gRPC"};
  app.set_version_flag("--version", pipeflow::version_text("pipeflow-server"));
  app.add_option("--data", options.data_dir, "Data directory: the database pipeflow.db and results/")->required();
  app.add_option("--listen", options.listen,
                 "Address to serve, HOST:PORT, [IPV6]:PORT or unix:PATH (a HOST alone: port " +
                     std::to_string(pipeflow::kDefaultServerPort) +
                     "); port 0 picks a free one (see DATA/server.address)")
      ->capture_default_str()
      ->transform(pipeflow::server_address_check(pipeflow::PortZero::allowed));
  app.add_option("--http", options.http,
                 "Address (HOST:PORT) of a read-only status page and its JSON, served over HTTP (HTTPS with "
                 "--tls-cert); port 0 picks a free one (see DATA/http.address)");
  app.add_option("--local-workers", options.local_workers, "Worker processes to start and supervise here")
      ->check(CLI::Range(0, 256));
  app.add_option("--worker-threads", options.worker_threads, "Jobs each local worker runs at once")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_option("--worker-program", options.worker_program, "pipeflow-worker to start (default: next to this one)");
  app.add_option("--tls-cert", options.tls_cert, "PEM certificate chain: serve TLS")->check(CLI::ExistingFile);
  app.add_option("--tls-key", options.tls_key, "PEM private key of --tls-cert")->check(CLI::ExistingFile);
  app.add_option("--token-file", options.token_file, "Shared secret every call must carry (client and worker)")
      ->check(CLI::ExistingFile);
  app.add_option("--worker-token-file", options.worker_token_file,
                 "Shared secret that opens the Worker service only")
      ->check(CLI::ExistingFile);
  app.add_option("--lease", options.lease_seconds, "Seconds a job stays leased without a heartbeat")
      ->check(CLI::Range(2, 3600))
      ->capture_default_str();
  app.add_option("--max-attempts", options.max_attempts, "Attempts a job may fail with a worker error")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--max-lost-workers", options.max_lost_workers,
                 "Times a job's worker may stop heartbeating before the job fails instead of being requeued")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--max-threads", options.max_threads,
                 "Threads serving calls at once; calls beyond them are refused with RESOURCE_EXHAUSTED")
      ->check(CLI::Range(8, 65536))
      ->capture_default_str();
  app.add_option("--live-rows-per-job", options.live_rows_per_job_mib,
                 "MiB of a job's latest field rows held in memory for Watch (older ones are read from its result file)")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  app.add_option("--live-rows-total", options.live_rows_total_mib, "MiB of field rows held in memory over all jobs")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  app.add_option("--max-result-size", options.max_result_size, "Bytes a result or checkpoint file may have")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 50))
      ->capture_default_str();
  app.add_option("--synchronous", options.synchronous,
                 "SQLite synchronous mode: full survives power loss, normal only process crashes")
      ->check(CLI::IsMember({"full", "normal"}))
      ->capture_default_str();
  app.add_option("--log-level", options.log_level, "Lines to log, this level and above (local workers too)")
      ->check(CLI::IsMember(pipeflow::logging::kLevelNames))
      ->capture_default_str();
  app.add_option("--worker-log-size", options.worker_log_bytes,
                 "Bytes a local worker's log file may reach before it rotates (suffixes: KiB, MiB)")
      ->transform(CLI::AsSizeValue(false))
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 40))
      ->capture_default_str();
  app.add_option("--worker-log-files", options.worker_log_files,
                 "Files of each local worker's log kept, the current one among them")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000}))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? exit_status(ExitCode::ok) : exit_status(ExitCode::bad_input);
  }
  pipeflow::logging::setup_logging("pipeflow-server", options.log_level);
  try {
    return serve(options);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return exit_status(ExitCode::other);
  }
}
