// Throughput of the service with no-op jobs (jobs per second): a worker's whole round over gRPC on
// loopback against an in-process server. Claim (the server loads the job's scene), then Upload of a
// 1 KiB result file and its summary, committed as a real one is (temporary file, fsync, rename, fsync
// of the directory, the row). With synchronous FULL (the default) and NORMAL.
#include <benchmark/benchmark.h>
#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "coordinator.h"
#include "common/fnv1a.h"
#include "pipeflow_service.h"
#include "worker_service.h"

namespace {

namespace server = pipeflow::server;
namespace v1 = pipeflow::v1;

template <class T>
T value_of(server::Result<T> result) {
  if (!result.ok()) throw std::runtime_error(result.status().message());
  return std::move(result).value();
}

// A valid scene that no worker runs here: the server loads and validates it at each claim.
constexpr const char* kScene = R"(
particles { fill_fraction: 0.15 }
pipe { diameter_ratio: 4 length: 0.01 }
run { duration: 0.001 }
)";

std::unique_ptr<grpc::ClientContext> context() {
  auto context = std::make_unique<grpc::ClientContext>();
  context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  return context;
}

void claim_and_upload(benchmark::State& state, server::sqlite::Synchronous synchronous) {
  const auto dir = std::filesystem::temp_directory_path() / ("pipeflow-bench-service-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  {
    server::CoordinatorOptions options;
    options.data_dir = dir;
    options.store.synchronous = synchronous;
    options.code_version = "bench";
    auto coordinator = value_of(server::Coordinator::open(options));
    // One queued job for every iteration the benchmark may run, queued before the clock starts.
    std::vector<server::SceneToRun> scenes;
    for (benchmark::IterationCount n = 0; n < state.max_iterations; ++n)
      scenes.push_back({.text = "seed: " + std::to_string(n + 1) + kScene,
                        .resolved_text = "seed: " + std::to_string(n + 1) + kScene,
                        .code_version = "bench",
                        .hash = static_cast<std::uint64_t>(n)});
    value_of(coordinator->with_store([&](server::JobStore& store, server::Timestamp now) {
      return store.create_sweep("bench", scenes, false, now);
    }));

    const server::AccessControl open_access;
    server::PipeflowService pipeflow_service(*coordinator, open_access);
    server::WorkerService worker_service(*coordinator, open_access);
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(&pipeflow_service);
    builder.RegisterService(&worker_service);
    const std::unique_ptr<grpc::Server> grpc_server = builder.BuildAndStart();
    const auto worker = v1::Worker::NewStub(
        grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));

    const std::string file(1024, 'x');
    v1::ClaimRequest claim;
    claim.set_worker_id("bench-worker");
    claim.set_code_version("bench");
    v1::UploadRequest chunk, end;
    chunk.mutable_result_chunk()->set_data(file);
    end.mutable_end()->mutable_summary()->set_steps(1);
    end.mutable_end()->set_result_size(file.size());
    end.mutable_end()->set_result_digest(pipeflow::fnv1a64(file));
    for (auto _ : state) {
      v1::ClaimResponse claimed;
      const grpc::Status status = worker->Claim(context().get(), claim, &claimed);
      if (!status.ok() || !claimed.has_assignment()) throw std::runtime_error("no job claimed: " + status.error_message());
      v1::UploadRequest header;
      header.mutable_header()->set_job_id(claimed.assignment().job_id());
      header.mutable_header()->set_attempt_token(claimed.assignment().attempt_token());
      v1::UploadResponse response;
      const auto call = context();
      const auto upload = worker->Upload(call.get(), &response);
      upload->Write(header);
      upload->Write(chunk);
      upload->Write(end);
      upload->WritesDone();
      if (!upload->Finish().ok() || !response.committed()) throw std::runtime_error("the result was not committed");
    }
    grpc_server->Shutdown();
  }
  std::filesystem::remove_all(dir);
  state.counters["jobs_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// Real time: the cost is waiting for the disk and the other side, not this thread's CPU.
BENCHMARK_CAPTURE(claim_and_upload, synchronous_full, server::sqlite::Synchronous::full)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(claim_and_upload, synchronous_normal, server::sqlite::Synchronous::normal)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
