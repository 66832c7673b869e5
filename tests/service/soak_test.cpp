// The soak: clients submitting jobs and watching their field rows while workers run them, for minutes
// (PIPEFLOW_SOAK_SECONDS, default 180). The server's and the workers' resident memory must stay flat:
// what they hold is bounded by configuration (the live view's window), not by what has run. Labelled
// `soak`, left out of deploy/test.sh's default; README "Reliability" gives a run's figures.
#include <atomic>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <thread>

#include "scene/scene_file.h"
#include "service_harness.h"
#include "support/test_support.h"

namespace pipeflow::testing {
namespace {

constexpr int kClients = 4;
constexpr int kWorkers = 2;

// Resident memory of a process in MiB (VmRSS of /proc/PID/status).
double rss_mib(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);)
    if (line.starts_with("VmRSS:")) return std::stod(line.substr(6)) / 1024;
  return 0;
}

// One client's loop: submit a job of its own seed, watch it with its field rows to the end; checks that
// every row comes once, in order, or is announced as gone.
void client_loop(const Server& server, int client, const std::atomic<bool>& stop, std::atomic<int>& jobs,
                 std::atomic<std::uint64_t>& rows, std::atomic<int>& errors) {
  auto stub = server.client();
  for (int round = 0; !stop; ++round) {
    v1::SubmitRequest submit;
    *submit.mutable_scene() = scene::parse_scene(kTinyFlowScene, "soak", false);
    submit.mutable_scene()->set_seed(static_cast<std::uint64_t>(1000 * client + round + 1));
    submit.mutable_scene()->mutable_run()->set_duration(0.02);
    submit.mutable_scene()->mutable_measure()->set_slabs(5000);  // 80 kB rows, 100 a job
    v1::SubmitResponse submitted;
    if (!stub->Submit(context().get(), submit, &submitted).ok()) {
      ++errors;
      continue;
    }
    v1::WatchRequest request;
    request.set_id(submitted.job().id());
    request.set_field_rows(true);
    grpc::ClientContext call;
    call.set_deadline(std::chrono::system_clock::now() + std::chrono::minutes(5));
    auto stream = stub->Watch(&call, request);
    std::uint64_t next = 0;
    v1::WatchEvent event;
    while (stream->Read(&event)) {
      if (event.has_field_rows_gone()) next += event.field_rows_gone().count();
      for (const v1::FieldRow& row : event.field_rows()) {
        if (row.sample() != next) ++errors;
        next = row.sample() + 1;
        ++rows;
      }
    }
    if (!stream->Finish().ok()) ++errors;
    ++jobs;
  }
}

TEST(Soak, ServerAndWorkerMemoryStayFlatUnderClientsAndWorkers) {
  const char* seconds_text = std::getenv("PIPEFLOW_SOAK_SECONDS");
  const auto duration = std::chrono::seconds(seconds_text != nullptr ? std::atoi(seconds_text) : 180);
  // Two malloc arenas for the server and the workers (unless the caller chose): with glibc's default of
  // eight per core, a process of many threads (gRPC's) grows for minutes while its arenas fill, which
  // hides what it holds. README "Soak" gives the figures of both.
  ::setenv("MALLOC_ARENA_MAX", "2", 0);
  ScratchDir dir;
  Server server(dir / "data", {"--live-rows-per-job", "2", "--live-rows-total", "16"});
  std::vector<std::unique_ptr<Process>> workers;
  for (int i = 0; i < kWorkers; ++i)
    workers.push_back(start_worker(server.address(), dir / ("worker" + std::to_string(i) + ".log")));

  std::atomic<bool> stop{false};
  std::atomic<int> jobs{0}, errors{0};
  std::atomic<std::uint64_t> rows{0};
  std::vector<std::thread> clients;
  for (int client = 0; client < kClients; ++client)
    clients.emplace_back(client_loop, std::cref(server), client, std::cref(stop), std::ref(jobs), std::ref(rows),
                         std::ref(errors));

  // RSS every 10 s; the first minute is the warm-up (allocator pools, gRPC's buffers, SQLite's cache).
  std::vector<double> server_rss, worker_rss;
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < duration) {
    std::this_thread::sleep_for(std::chrono::seconds(10));
    double worker_max = 0;
    for (const auto& worker : workers) worker_max = std::max(worker_max, rss_mib(worker->pid()));
    server_rss.push_back(rss_mib(server.pid()));
    worker_rss.push_back(worker_max);
    std::cout << "soak: " << 10 * server_rss.size() << " s, " << jobs << " jobs, " << rows << " rows watched: server "
              << server_rss.back() << " MiB, largest worker " << worker_max << " MiB" << std::endl;
  }
  stop = true;
  for (std::thread& client : clients) client.join();

  EXPECT_EQ(errors, 0);
  ASSERT_GE(server_rss.size(), 12u) << "at least two minutes: a warm-up and a measured part";
  const auto peak = [](const std::vector<double>& series, std::size_t from, std::size_t to) {
    return *std::max_element(series.begin() + static_cast<std::ptrdiff_t>(from),
                             series.begin() + static_cast<std::ptrdiff_t>(to));
  };
  const std::size_t warm = 6, middle = warm + (server_rss.size() - warm) / 2;
  // Flat: the second half of the measured part peaks no higher than the first half, give or take 10 %
  // (the allocator's slack), while every job's rows (8 MB each) would otherwise add up.
  EXPECT_LE(peak(server_rss, middle, server_rss.size()), 1.1 * peak(server_rss, warm, middle));
  EXPECT_LE(peak(worker_rss, middle, worker_rss.size()), 1.1 * peak(worker_rss, warm, middle));
  std::cout << "soak: " << duration.count() << " s, " << kClients << " clients x " << kWorkers << " workers, "
            << jobs << " jobs, " << rows << " rows watched; server peak " << peak(server_rss, warm, server_rss.size())
            << " MiB after the warm-up, workers " << peak(worker_rss, warm, worker_rss.size()) << " MiB" << std::endl;
}

}  // namespace
}  // namespace pipeflow::testing
