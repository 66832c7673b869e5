// pipeflow watch ID [--for SECONDS]: live progress of a job or a sweep until all of it is finished.
#include <unistd.h>

#include <algorithm>
#include <iostream>
#include <memory>
#include <thread>

#include "commands.h"
#include "common/command_line.h"
#include "connection.h"
#include "naming.h"
#include "job_table.h"
#include "output.h"
#include "status_display.h"
#include "watch_display.h"

namespace pipeflow::client {

namespace {
using Clock = std::chrono::system_clock;
constexpr std::chrono::seconds kFirstBackoff{1};
constexpr std::chrono::seconds kMostBackoff{30};

struct WatchOptions {
  std::string id;
  double seconds = 0;  // --for; 0: until finished
  OutputFormat format = OutputFormat::table;
};

// Follows the Watch stream into `watched` until it ends OK (true) or `until` passes (false). A stream
// that ends UNAVAILABLE or at a deadline after it delivered events is reopened with backoff; the
// server then describes every job again. An error before any event is the caller's.
bool follow(Connection& connection, const std::string& id, std::optional<Clock::time_point> until,
            WatchedJobs& watched, WatchDisplay& display) {
  v1::WatchRequest request;
  request.set_id(id);
  bool any_event = false;
  auto backoff = kFirstBackoff;
  while (true) {
    grpc::ClientContext context;
    connection.authorize(context);
    if (until) context.set_deadline(*until);
    const auto reader = connection.stub().Watch(&context, request);
    v1::WatchEvent event;
    while (reader->Read(&event)) {
      watched.apply(event);
      display.update();
      any_event = true;
      backoff = kFirstBackoff;
    }
    const grpc::Status status = reader->Finish();
    if (status.ok()) return true;
    if (until && Clock::now() >= *until) return false;
    const bool reopen = status.error_code() == grpc::StatusCode::UNAVAILABLE ||
                        status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED;
    if (!any_event || !reopen) throw RpcError(status);
    display.note("watch: the stream ended (" + std::string(code_name(status.error_code())) + ": " +
                 status.error_message() + "); reopening it in " + std::to_string(backoff.count()) + " s");
    std::this_thread::sleep_for(until ? std::min<Clock::duration>(backoff, *until - Clock::now()) : backoff);
    backoff = std::min(2 * backoff, kMostBackoff);
  }
}

// Exit code 8 unless every job succeeded.
void require_success(const std::vector<v1::Job>& jobs) {
  std::size_t failed = 0, cancelled = 0, unfinished = 0;
  for (const v1::Job& job : jobs) {
    failed += job.state() == v1::FAILED;
    cancelled += job.state() == v1::CANCELLED;
    unfinished += job.state() == v1::QUEUED || job.state() == v1::RUNNING;
  }
  if (failed + cancelled + unfinished == 0) return;
  throw ClientError(ExitCode::jobs_unsuccessful,
                    std::to_string(failed + cancelled + unfinished) + " of " + std::to_string(jobs.size()) +
                        " jobs did not succeed: " + std::to_string(failed) + " failed, " +
                        std::to_string(cancelled) + " cancelled" +
                        (unfinished ? ", " + std::to_string(unfinished) + " not finished" : ""));
}

void run_watch(const ClientOptions& client, const WatchOptions& options) {
  Connection connection(client);
  WatchedJobs watched;
  WatchDisplay display(std::cerr, isatty(STDERR_FILENO) != 0, watched);
  std::optional<Clock::time_point> until;
  if (options.seconds > 0)
    until = Clock::now() +
            std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.seconds));

  const bool finished = follow(connection, id_or_sweep_name(connection, options.id), until, watched, display);
  display.finish();
  print_jobs(std::cout, watched.jobs(), options.format);
  if (!finished)
    throw ClientError(ExitCode::unreachable,
                      formatted("--for %g s ran out before everything finished", options.seconds));
  require_success(watched.jobs());
}
}  // namespace

void add_watch_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<WatchOptions>();
  CLI::App* watch = app.add_subcommand(
      "watch",
      "Follow a job or a sweep until it is finished, then print its jobs (exit 8 unless all succeeded)");
  watch->add_option("id", options->id, "Job or sweep id, e.g. j42 or s3, or a sweep's name")->required();
  watch->add_option("--for", options->seconds, "Stop watching after this many seconds (exit 5)")
      ->check(pipeflow::kPositiveNumber);
  add_output_option(*watch, options->format);
  watch->callback([&client, options] { run_watch(client, *options); });
}

}  // namespace pipeflow::client
