// The service end to end: a real pipeflow-server and real workers on loopback.
#include <google/protobuf/text_format.h>

#include <atomic>
#include <set>
#include <thread>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "common/fnv1a.h"
#include "identity/code_identity.h"
#include "job_store.h"
#include "runfile/h5md_format.h"
#include "runfile/run_file.h"
#include "scene/scene_file.h"
#include "service_harness.h"
#include "support/h5_datasets.h"
#include "support/test_support.h"

namespace pipeflow::testing {
namespace {

using testing::kTinyFlowScene;
using testing::ScratchDir;

v1::Scene tiny_scene(double duration = 0.002) {
  v1::Scene scene = scene::parse_scene(kTinyFlowScene, "tiny", false);
  scene.mutable_run()->set_duration(duration);
  return scene;
}

// A run of a few seconds: long enough to kill or cancel its worker mid-run.
v1::Scene slow_scene() { return tiny_scene(3.0); }

v1::Job get_job(v1::Pipeflow::Stub& stub, const std::string& id) {
  v1::GetJobRequest request;
  request.set_job_id(id);
  v1::Job job;
  const grpc::Status status = stub.GetJob(context().get(), request, &job);
  EXPECT_TRUE(status.ok()) << status.error_message();
  return job;
}

std::string submit(v1::Pipeflow::Stub& stub, const v1::Scene& scene, bool force = false) {
  v1::SubmitRequest request;
  *request.mutable_scene() = scene;
  request.set_force(force);
  v1::SubmitResponse response;
  const grpc::Status status = stub.Submit(context().get(), request, &response);
  EXPECT_TRUE(status.ok()) << status.error_message();
  return response.job().id();
}

// Cancel of a job or sweep: the call's status, and how many jobs it cancelled in `cancelled`.
grpc::Status cancel(v1::Pipeflow::Stub& stub, const std::string& id, std::uint64_t* cancelled = nullptr) {
  v1::CancelRequest request;
  request.set_id(id);
  v1::CancelResponse response;
  const grpc::Status status = stub.Cancel(context().get(), request, &response);
  if (cancelled != nullptr) *cancelled = response.cancelled();
  return status;
}

std::vector<v1::Job> list_jobs(v1::Pipeflow::Stub& stub, const std::string& sweep = "") {
  std::vector<v1::Job> jobs;
  v1::ListJobsRequest request;
  request.set_sweep_id(sweep);
  for (;;) {
    v1::ListJobsResponse response;
    const grpc::Status status = stub.ListJobs(context().get(), request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    jobs.insert(jobs.end(), response.jobs().begin(), response.jobs().end());
    if (!status.ok() || response.next_page_token().empty()) return jobs;
    request.set_page_token(response.next_page_token());
  }
}

bool is_finished(v1::JobState state) {
  return state == v1::SUCCEEDED || state == v1::FAILED || state == v1::CANCELLED;
}

bool wait_for_job(v1::Pipeflow::Stub& stub, const std::string& id, const std::function<bool(const v1::Job&)>& done,
                  std::chrono::seconds timeout = std::chrono::seconds(60)) {
  return wait_until([&] { return done(get_job(stub, id)); }, timeout);
}

bool all_finished(v1::Pipeflow::Stub& stub, const std::string& sweep) {
  for (const v1::Job& job : list_jobs(stub, sweep))
    if (!is_finished(job.state())) return false;
  return true;
}

std::string submit_sweep(v1::Pipeflow::Stub& stub, const std::string& text) {
  v1::SubmitSweepRequest request;
  EXPECT_TRUE(google::protobuf::TextFormat::ParseFromString(text, request.mutable_sweep()));
  v1::SubmitSweepResponse response;
  const grpc::Status status = stub.SubmitSweep(context().get(), request, &response);
  EXPECT_TRUE(status.ok()) << status.error_message();
  return response.sweep_id();
}

std::string download(v1::Pipeflow::Stub& stub, const std::string& job) {
  v1::GetResultRequest request;
  request.set_job_id(job);
  auto call = context();
  auto reader = stub.GetResult(call.get(), request);
  std::string bytes;
  v1::ResultChunk chunk;
  while (reader->Read(&chunk)) {
    EXPECT_EQ(chunk.offset(), bytes.size());
    bytes += chunk.data();
  }
  EXPECT_TRUE(reader->Finish().ok());
  return bytes;
}

// The result files in the data directory, and whether a partial one was left.
std::vector<std::filesystem::path> result_files(const std::filesystem::path& data_dir) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(data_dir / "results")) files.push_back(entry.path());
  return files;
}

// The database passes SQLite's integrity check (opened after the server stopped: it is the only user).
void expect_database_intact(const std::filesystem::path& data_dir) {
  auto store = server::JobStore::open(data_dir / "pipeflow.db", {});
  ASSERT_TRUE(store.ok()) << store.status().message();
  const server::Status integrity = store->check_integrity();
  EXPECT_TRUE(integrity.ok()) << integrity.message();
}

constexpr const char* kTwelvePointSweep = R"(
base {
  seed: 3
  particles { fill_fraction: 0.15 }
  pipe { diameter_ratio: 4 length: 0.01 }
  run { duration: 0.002 }
  measure { sample_interval: 0.0002 snapshot_interval: 0.001 }
}
axes { path: "pipe.diameter_ratio" values: [4, 4.5, 5] }
axes { path: "seed" range { first: 1 count: 4 } }
)";

TEST(Service, SweepOverTwoWorkersGivesItsStudyAndFilesAsLocalRuns) {
  ScratchDir dir;
  Server server(dir / "data");
  auto first = start_worker(server.address(), dir / "worker1.log");
  auto second = start_worker(server.address(), dir / "worker2.log");
  auto stub = server.client();

  const std::string sweep = submit_sweep(*stub, kTwelvePointSweep);
  ASSERT_TRUE(wait_until([&] { return all_finished(*stub, sweep); }, std::chrono::seconds(120))) << server.log();
  const std::vector<v1::Job> jobs = list_jobs(*stub, sweep);
  ASSERT_EQ(jobs.size(), 12u);
  std::set<std::string> workers;
  for (const v1::Job& job : jobs) {
    EXPECT_EQ(job.state(), v1::SUCCEEDED) << job.id() << ": " << job.failure().message();
    EXPECT_GT(job.summary().steps(), 0u);
    EXPECT_GT(job.summary().neighbor_rebuilds(), 0u);  // the whole summary went through the store
    EXPECT_GT(job.summary().wall_time_outside_core(), 0);
    EXPECT_LT(job.summary().wall_time_outside_core(), job.summary().wall_time());
    EXPECT_GT(job.summary().derived_size(), 0);
    workers.insert(job.worker_id());
  }
  EXPECT_EQ(workers.size(), 2u) << "both workers ran jobs";
  EXPECT_EQ(result_files(server.data_dir()).size(), 12u);

  v1::GetStudyRequest study_request;
  study_request.set_sweep_id(sweep);
  v1::Study study;
  ASSERT_TRUE(stub->GetStudy(context().get(), study_request, &study).ok());
  ASSERT_EQ(study.parameters_size(), 1);
  EXPECT_EQ(study.parameters(0), "pipe.diameter_ratio");
  ASSERT_EQ(study.rows_size(), 3);
  const std::vector<std::string> ratios{"4", "4.5", "5"};
  for (int i = 0; i < 3; ++i) {
    const v1::StudyRow& row = study.rows(i);
    EXPECT_EQ(row.point_values(0).value(), ratios[i]);
    EXPECT_EQ(row.runs(), 4u);
    EXPECT_EQ(row.succeeded(), 4u);
    // The row's statistics are those of its four jobs' summaries.
    double sum = 0;
    for (const v1::Job& job : jobs)
      if (job.point_values(0).value() == ratios[i]) sum += job.summary().mass_flux();
    EXPECT_DOUBLE_EQ(row.mass_flux().mean(), sum / 4);
    EXPECT_GT(row.mass_flux().standard_error(), 0);
  }

  // The downloaded file holds what a local run of the same scene and seed writes.
  const v1::Job job = get_job(*stub, jobs[5].id());
  const std::filesystem::path served = dir / "served.h5";
  std::ofstream(served, std::ios::binary) << download(*stub, job.id());
  const std::filesystem::path scene = dir.write("point.scene", scene::print_scene(job.scene()));
  const std::filesystem::path local = dir / "local.h5";
  ASSERT_EQ(std::system((std::string(PIPEFLOW_WORKER) + " run " + scene.string() + " --out " + local.string() +
                         " > /dev/null 2>&1")
                            .c_str()),
            0);
  const runfile::RunFile served_file(served), local_file(local);
  using namespace runfile;
  for (const std::string& dataset :
       {snapshot(kPosition).value(), snapshot(kVelocity).value(), observable(kPackingFraction).value(),
        observable(kSlabMassFlux).value(), observable(kKineticEnergyTranslational).value(),
        observable(kMassFlux).value()}) {
    const auto a = served_file.read(dataset), b = local_file.read(dataset);
    EXPECT_EQ(a.shape, b.shape) << dataset;
    EXPECT_EQ(a.values, b.values) << dataset;
  }
  for (const std::string& dataset : {parameter(kSceneGiven), parameter(kScene), parameter(kEffects)})
    EXPECT_EQ(served_file.read_strings(dataset), local_file.read_strings(dataset)) << dataset;
}

TEST(Service, IdenticalSceneIsNotRunTwiceUnlessForced) {
  ScratchDir dir;
  Server server(dir / "data");
  auto worker = start_worker(server.address(), dir / "worker.log");
  auto stub = server.client();
  const std::string first = submit(*stub, tiny_scene());
  ASSERT_TRUE(wait_for_job(*stub, first, [](const v1::Job& job) { return job.state() == v1::SUCCEEDED; }));

  v1::SubmitRequest request;
  *request.mutable_scene() = tiny_scene();
  v1::SubmitResponse again;
  ASSERT_TRUE(stub->Submit(context().get(), request, &again).ok());
  EXPECT_TRUE(again.reused());
  EXPECT_EQ(again.job().id(), first);
  const std::string forced = submit(*stub, tiny_scene(), /*force=*/true);
  EXPECT_NE(forced, first);
}

// The data directory is its owner's alone: the directory 0700, the database and results 0600.
TEST(Service, TheDataDirectoryAndItsFilesAreTheOwnersOnly) {
  ScratchDir dir;
  Server server(dir / "data");
  auto worker = start_worker(server.address(), dir / "worker.log");
  auto stub = server.client();
  const std::string job = submit(*stub, tiny_scene());
  ASSERT_TRUE(wait_for_job(*stub, job, [](const v1::Job& job) { return job.state() == v1::SUCCEEDED; }));
  using std::filesystem::perms;
  const auto mode = [](const std::filesystem::path& path) {
    return std::filesystem::status(path).permissions() & perms::all;
  };
  EXPECT_EQ(mode(server.data_dir()), perms::owner_all);
  for (const std::string name : {"results", "checkpoints"}) EXPECT_EQ(mode(server.data_dir() / name), perms::owner_all) << name;
  EXPECT_EQ(mode(server.data_dir() / "pipeflow.db"), perms::owner_read | perms::owner_write);
  const auto results = result_files(server.data_dir());
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(mode(results[0]), perms::owner_read | perms::owner_write);
}

TEST(Service, KilledWorkersJobIsRequeuedAndStoredOnce) {
  ScratchDir dir;
  Server server(dir / "data", {"--lease", "3"});
  auto doomed = start_worker(server.address(), dir / "doomed.log");
  auto stub = server.client();
  const std::string job = submit(*stub, slow_scene());
  ASSERT_TRUE(wait_for_job(*stub, job, [](const v1::Job& j) { return j.progress().step() > 0; }))
      << "the worker reports progress";
  doomed->kill(SIGKILL);

  auto rescuer = start_worker(server.address(), dir / "rescuer.log");
  ASSERT_TRUE(wait_for_job(*stub, job, [](const v1::Job& j) { return is_finished(j.state()); },
                           std::chrono::seconds(90)));
  const v1::Job finished = get_job(*stub, job);
  EXPECT_EQ(finished.state(), v1::SUCCEEDED) << finished.failure().message();
  EXPECT_EQ(finished.attempts(), 0u) << "a lost worker does not count against the job";
  EXPECT_EQ(result_files(server.data_dir()).size(), 1u);
  EXPECT_NE(server.log().find(job + " requeued"), std::string::npos);
  server.stop();
  expect_database_intact(server.data_dir());
}

// The paper's model through a helical startup into the smooth pipe, 1.5 s of work per 0.45 s of `duration`
// on this machine (2026-12-18): long enough to stop its worker mid-run.
v1::Scene helix_startup_scene(double duration = 0.45) {
  v1::Scene scene = scene::read_scene_file(std::filesystem::path(PIPEFLOW_EXAMPLES_DIR) / "df2.5-jamming-short.scene");
  for (const char* o : {"measure.snapshot_interval=0.05", "measure.settle_time=0.35"}) scene::apply_override(scene, o);
  scene::apply_override(scene, "run.duration=" + std::to_string(duration));
  return scene;
}

// The same scene run by pipeflow-worker run on this machine, uninterrupted.
std::filesystem::path run_locally(const ScratchDir& dir, const v1::Scene& scene) {
  std::ofstream(dir / "local.scene") << scene::print_scene(scene);
  const CommandResult local =
      run_command({PIPEFLOW_WORKER, "run", (dir / "local.scene").string(), "--out", (dir / "local.h5").string()},
                  dir / "local");
  EXPECT_EQ(local.exit_code, 0) << local.err;
  return dir / "local.h5";
}

std::filesystem::path save_result(v1::Pipeflow::Stub& stub, const std::string& job, const std::filesystem::path& path) {
  std::ofstream(path, std::ios::binary) << download(stub, job);
  return path;
}

bool checkpoints_removed(const std::filesystem::path& data_dir) {
  return std::filesystem::is_empty(data_dir / "checkpoints");
}

TEST(Service, StoppedWorkerHandsItsJobBackAndTheNextAttemptResumesBitwise) {
  ScratchDir dir;
  Server server(dir / "data", {"--lease", "3"});  // progress every 0.75 s
  auto stub = server.client();
  auto stopped = start_worker(server.address(), dir / "stopped.log");
  const std::string job = submit(*stub, helix_startup_scene());
  ASSERT_TRUE(wait_for_job(*stub, job, [](const v1::Job& j) { return j.progress().step() > 0; }));

  // SIGTERM: checkpoint at the next pause point, upload it, hand the job back, exit 0.
  const auto signalled = std::chrono::steady_clock::now();
  const int status = stopped->kill(SIGTERM);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count();
  ASSERT_TRUE(WIFEXITED(status)) << read_text(dir / "stopped.log");
  EXPECT_EQ(WEXITSTATUS(status), 0) << read_text(dir / "stopped.log");
  EXPECT_LT(seconds, 10.0) << "well within Slurm's KillWait of 30 s";
  const v1::Job handed_back = get_job(*stub, job);
  ASSERT_EQ(handed_back.state(), v1::QUEUED) << "requeued at once, not when its lease ends";
  EXPECT_EQ(handed_back.releases(), 1u);
  EXPECT_EQ(handed_back.attempts(), 0u) << "a release is not a failed attempt";
  ASSERT_TRUE(handed_back.has_checkpoint_step());
  EXPECT_GT(handed_back.checkpoint_step(), 0u);

  auto next = start_worker(server.address(), dir / "next.log");
  ASSERT_TRUE(wait_for_job(*stub, job, [](const v1::Job& j) { return is_finished(j.state()); }, std::chrono::seconds(120)));
  const v1::Job finished = get_job(*stub, job);
  ASSERT_EQ(finished.state(), v1::SUCCEEDED) << finished.failure().message();
  EXPECT_NE(read_text(dir / "next.log").find("resuming from the checkpoint at step " +
                                             std::to_string(handed_back.checkpoint_step())),
            std::string::npos)
      << read_text(dir / "next.log");
  expect_same_datasets(run_locally(dir, helix_startup_scene()), save_result(*stub, job, dir / "service.h5"));
  EXPECT_TRUE(wait_until([&] { return checkpoints_removed(server.data_dir()); }, std::chrono::seconds(5)))
      << "a finished job's checkpoint is removed";
}

TEST(Service, KilledWorkersJobResumesFromItsPeriodicCheckpoint) {
  ScratchDir dir;
  Server server(dir / "data", {"--lease", "3"});
  auto stub = server.client();
  auto doomed = start_worker(server.address(), dir / "doomed.log", {"--checkpoint-interval", "1"});
  // The first checkpoint, after 1 s, reaches the server with the next heartbeat, up to 0.75 s later: the
  // run must outlast that by far (at 0.45 s of duration, 1.5 s of work, it often ended first).
  const v1::Scene scene = helix_startup_scene(1.5);
  const std::string job = submit(*stub, scene);
  ASSERT_TRUE(wait_for_job(*stub, job, [](const v1::Job& j) { return j.has_checkpoint_step(); }))
      << read_text(dir / "doomed.log");
  doomed->kill(SIGKILL);

  auto rescuer = start_worker(server.address(), dir / "rescuer.log");
  ASSERT_TRUE(wait_for_job(*stub, job, [](const v1::Job& j) { return is_finished(j.state()); }, std::chrono::seconds(120)));
  ASSERT_EQ(get_job(*stub, job).state(), v1::SUCCEEDED);
  EXPECT_NE(read_text(dir / "rescuer.log").find("resuming from the checkpoint"), std::string::npos)
      << read_text(dir / "rescuer.log");
  expect_same_datasets(run_locally(dir, scene), save_result(*stub, job, dir / "service.h5"));
}

// The work directory of a worker killed before its exit (its run file, partial files) is removed by the
// next worker that starts, and a worker that exits removes its own.
TEST(Service, AStartingWorkerRemovesTheWorkDirectoriesOfDeadWorkers) {
  ScratchDir dir;
  Server server(dir / "data");
  const std::filesystem::path temp = dir / "tmp";
  const pid_t gone = ::fork();
  if (gone == 0) ::_exit(0);
  ::waitpid(gone, nullptr, 0);
  const std::filesystem::path dead = temp / ("pipeflow-worker-" + std::to_string(gone));
  std::filesystem::create_directories(dead);
  std::ofstream(dead / "j1-0123456789abcdef.h5.partial") << "cut off";
  const std::filesystem::path other = temp / "pipeflow-worker-notes";  // not a worker's: kept
  std::filesystem::create_directories(other);
  const CommandResult idle = run_command({PIPEFLOW_WORKER, "serve", "--exit-when-idle", "1"}, dir / "idle",
                                         {"PIPEFLOW_SERVER=" + server.address(), "TMPDIR=" + temp.string()},
                                         std::chrono::seconds(30));
  EXPECT_EQ(idle.exit_code, 0) << idle.err;
  std::vector<std::string> left;
  for (const auto& entry : std::filesystem::directory_iterator(temp)) left.push_back(entry.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"pipeflow-worker-notes"});
}

TEST(Service, WorkerExitsWhenIdleOrAfterItsJobsAndFindsTheServerInItsEnvironment) {
  ScratchDir dir;
  Server server(dir / "data");
  auto stub = server.client();
  const auto started = std::chrono::steady_clock::now();
  const CommandResult idle = run_command({PIPEFLOW_WORKER, "serve", "--exit-when-idle", "1"}, dir / "idle",
                                         {"PIPEFLOW_SERVER=" + server.address()}, std::chrono::seconds(30));
  EXPECT_EQ(idle.exit_code, 0) << idle.err;
  EXPECT_LT(std::chrono::steady_clock::now() - started, std::chrono::seconds(10)) << "its claim waits no longer";
  EXPECT_NE(idle.err.find("serving " + server.address()), std::string::npos) << idle.err;

  const std::string first = submit(*stub, tiny_scene(0.002)), second = submit(*stub, tiny_scene(0.003));
  const CommandResult one = run_command({PIPEFLOW_WORKER, "serve", "--server", server.address(), "--max-jobs", "1"},
                                        dir / "one", {}, std::chrono::seconds(60));
  EXPECT_EQ(one.exit_code, 0) << one.err;
  EXPECT_EQ(get_job(*stub, first).state(), v1::SUCCEEDED);
  EXPECT_EQ(get_job(*stub, second).state(), v1::QUEUED) << "one job, then it exits";

  const CommandResult none = run_command({PIPEFLOW_WORKER, "serve"}, dir / "none", {"PIPEFLOW_SERVER="});
  EXPECT_EQ(none.exit_code, 2) << none.err;
  EXPECT_NE(none.err.find("PIPEFLOW_SERVER"), std::string::npos) << none.err;
}

TEST(Service, ReleaseAndCheckpointsOfAStaleAttemptAreRefused) {
  ScratchDir dir;
  Server server(dir / "data");
  auto stub = server.client();
  auto worker = server.worker_client();
  const std::string job = submit(*stub, tiny_scene());
  v1::ReleaseRequest release;
  release.set_job_id(job);
  release.set_attempt_token("not-a-token");
  v1::ReleaseResponse released;
  EXPECT_EQ(worker->Release(context().get(), release, &released).error_code(), grpc::StatusCode::ABORTED);
  v1::GetCheckpointRequest fetch;
  fetch.set_job_id(job);
  fetch.set_attempt_token("not-a-token");
  auto call = context();
  auto reader = worker->GetCheckpoint(call.get(), fetch);
  v1::ResultChunk chunk;
  EXPECT_FALSE(reader->Read(&chunk));
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::ABORTED);
  EXPECT_EQ(get_job(*stub, job).state(), v1::QUEUED);
}

TEST(Service, KilledServerRestartsWithNoJobLostOrDuplicated) {
  ScratchDir dir;
  Server server(dir / "data", {"--lease", "4"});
  auto first = start_worker(server.address(), dir / "worker1.log");
  auto second = start_worker(server.address(), dir / "worker2.log");
  auto stub = server.client();
  const std::string sweep = submit_sweep(*stub, std::string(kTwelvePointSweep) +
                                                    "axes { path: \"run.duration\" values: [0.3] }");
  ASSERT_TRUE(wait_until(
      [&] {
        int succeeded = 0;
        for (const v1::Job& job : list_jobs(*stub, sweep)) succeeded += job.state() == v1::SUCCEEDED;
        return succeeded >= 2;
      },
      std::chrono::seconds(60)));
  std::map<std::string, std::string> finished_before;  // job -> its result's bytes
  for (const v1::Job& job : list_jobs(*stub, sweep))
    if (job.state() == v1::SUCCEEDED) finished_before[job.id()] = download(*stub, job.id());

  server.kill_and_restart();  // the workers keep running and reconnect
  stub = server.client();
  ASSERT_TRUE(wait_until([&] { return all_finished(*stub, sweep); }, std::chrono::seconds(180))) << server.log();
  const std::vector<v1::Job> jobs = list_jobs(*stub, sweep);
  ASSERT_EQ(jobs.size(), 12u);
  for (const v1::Job& job : jobs) EXPECT_EQ(job.state(), v1::SUCCEEDED) << job.id();
  for (const auto& [job, bytes] : finished_before) EXPECT_EQ(download(*stub, job), bytes) << job;
  std::size_t partial = 0;
  const auto files = result_files(server.data_dir());
  for (const auto& file : files) partial += file.extension() == ".partial";
  EXPECT_EQ(partial, 0u);
  EXPECT_EQ(files.size(), 12u) << "one result per job";
  server.stop();
  expect_database_intact(server.data_dir());
}

TEST(Service, SecondServerOnTheSameDataIsRefused) {
  ScratchDir dir;
  Server server(dir / "data");
  std::filesystem::create_directories(server.data_dir() / "results");
  std::ofstream(server.data_dir() / "results" / "j9-cut-off.h5.0.partial") << "half an upload";
  const CommandResult second = run_command({PIPEFLOW_SERVER, "--data", server.data_dir().string(), "--listen",
                                            "127.0.0.1:0"},
                                           dir / "second");
  EXPECT_EQ(second.exit_code, 1);
  EXPECT_NE(second.err.find("in use by another pipeflow-server"), std::string::npos) << second.err;
  server.kill_and_restart();  // the lock goes with the killed process
  EXPECT_TRUE(result_files(server.data_dir()).empty()) << "a restart removes uploads a crash cut off";
}

// A busy port is refused: without SO_REUSEPORT off, a second server would share the port and clients
// would alternate between two databases.
TEST(Service, SecondServerOnTheSamePortExitsWith2) {
  ScratchDir dir;
  Server first(dir / "first");
  const CommandResult second =
      run_command({PIPEFLOW_SERVER, "--data", (dir / "second").string(), "--listen", first.address()}, dir / "second",
                  {}, std::chrono::seconds(30));
  EXPECT_EQ(second.exit_code, 2) << second.err;
  EXPECT_NE(second.err.find(first.address() + " is in use"), std::string::npos) << second.err;
}

// A data directory or a database the server cannot write is refused as read-only, before the lock file
// or SQLite fail on it with messages that say something else. The read-only mount exists only in the
// server's own mount namespace, so the test needs root.
TEST(Service, AReadOnlyDataDirectoryOrDatabaseIsRefusedAsSuch) {
  if (::geteuid() != 0 || !std::filesystem::exists("/usr/bin/unshare")) GTEST_SKIP() << "needs root and unshare";
  ScratchDir dir;
  const std::filesystem::path data = dir / "data";
  { Server made(data); }  // a data directory with its database
  const auto serve_with_read_only = [&](const std::filesystem::path& mounted) {
    const std::string script =
        R"(mount --bind "$1" "$1" && mount -o remount,bind,ro "$1" && exec "$2" --data "$3" --listen 127.0.0.1:0)";
    return run_command({"/usr/bin/unshare", "-m", "/bin/sh", "-c", script, "sh", mounted.string(), PIPEFLOW_SERVER,
                        data.string()},
                       dir / "read-only", {}, std::chrono::seconds(30));
  };
  for (const std::filesystem::path& mounted : {data, data / "pipeflow.db"}) {
    const CommandResult refused = serve_with_read_only(mounted);
    EXPECT_EQ(refused.exit_code, 1) << refused.err;
    EXPECT_NE(refused.err.find(mounted.string() + " is read-only (Read-only file system)"), std::string::npos)
        << refused.err;
  }
}

// Calls beyond --max-threads are refused with RESOURCE_EXHAUSTED instead of each taking a thread: Watch
// streams of a job that no worker runs stay open until cancelled.
TEST(Service, CallsBeyondTheThreadCapAreRefusedAndThreadsStayBounded) {
  ScratchDir dir;
  constexpr int kMaxThreads = 16, kWatches = 48;
  Server server(dir / "data", {"--max-threads", std::to_string(kMaxThreads)});
  auto stub = server.client();
  const std::string job = submit(*stub, tiny_scene());
  const auto threads = [&] {
    const std::string status = read_text("/proc/" + std::to_string(server.pid()) + "/status");
    const auto at = status.find("Threads:");
    return at == std::string::npos ? -1 : std::stoi(status.substr(at + 8));
  };
  // Those it has idle: main, maintenance, gRPC's own (timers, executor, pollers).
  const int idle = threads();
  std::atomic<int> served = 0, refused = 0, other = 0;
  std::vector<std::unique_ptr<grpc::ClientContext>> calls;
  std::vector<std::thread> watchers;
  for (int i = 0; i < kWatches; ++i) {
    calls.push_back(std::make_unique<grpc::ClientContext>());
    watchers.emplace_back([&, call = calls.back().get()] {
      v1::WatchRequest request;
      request.set_id(job);
      auto stream = stub->Watch(call, request);
      v1::WatchEvent event;
      if (stream->Read(&event)) {
        ++served;
        while (stream->Read(&event)) {
        }
      }
      const grpc::Status status = stream->Finish();
      if (status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) ++refused;
      else if (status.error_code() != grpc::StatusCode::CANCELLED) ++other;
    });
  }
  EXPECT_TRUE(wait_until([&] { return served + refused + other == kWatches; }, std::chrono::seconds(60)))
      << served << " served, " << refused << " refused";
  const int busy = threads();
  for (const auto& call : calls) call->TryCancel();
  for (std::thread& watcher : watchers) watcher.join();
  EXPECT_GT(refused, 0);
  EXPECT_EQ(other, 0);
  EXPECT_LE(served, kMaxThreads);
  EXPECT_GT(idle, 0);
  EXPECT_LE(busy, idle + kMaxThreads) << served << " served";
}

// A client that retries a submission after UNAVAILABLE sends the same request id: the server answers
// with what the first one made instead of queueing it again.
TEST(Service, ASubmissionRepeatedWithItsRequestIdIsQueuedOnce) {
  ScratchDir dir;
  Server server(dir / "data");
  auto stub = server.client();
  v1::SubmitSweepRequest request;
  v1::Sweep& sweep = *request.mutable_sweep();
  *sweep.mutable_base() = tiny_scene();
  v1::SweepAxis& seeds = *sweep.add_axes();
  seeds.set_path("seed");
  seeds.mutable_range()->set_first(1);
  seeds.mutable_range()->set_count(2);
  request.set_request_id("3f1c9a7e-retry");
  std::vector<std::string> sweeps;
  for (int attempt = 0; attempt < 2; ++attempt) {
    v1::SubmitSweepResponse response;
    const grpc::Status status = stub->SubmitSweep(context().get(), request, &response);
    ASSERT_TRUE(status.ok()) << status.error_message();
    sweeps.push_back(response.sweep_id());
  }
  EXPECT_EQ(sweeps[0], sweeps[1]);
  v1::ListJobsRequest list;
  v1::ListJobsResponse jobs;
  ASSERT_TRUE(stub->ListJobs(context().get(), list, &jobs).ok());
  EXPECT_EQ(jobs.jobs_size(), 2) << "the sweep's two jobs, once";
  // A request id is short and printable: it is stored.
  request.set_request_id(std::string(129, 'x'));
  v1::SubmitSweepResponse response;
  EXPECT_EQ(stub->SubmitSweep(context().get(), request, &response).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
}

TEST(Service, WorkerStartedBeforeTheServerConnectsWhenItComes) {
  ScratchDir dir;
  Server server(dir / "data");
  const std::string address = server.address();
  server.stop();
  auto worker = start_worker(address, dir / "worker.log");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  server.start(address);
  auto stub = server.client();
  const std::string job = submit(*stub, tiny_scene());
  EXPECT_TRUE(wait_for_job(*stub, job, [](const v1::Job& j) { return j.state() == v1::SUCCEEDED; }))
      << read_text(dir / "worker.log");
}

TEST(Service, CancelledRunningJobStopsWithinAHeartbeat) {
  ScratchDir dir;
  Server server(dir / "data", {"--lease", "4"});
  auto worker = start_worker(server.address(), dir / "worker.log");
  auto stub = server.client();
  const std::string job = submit(*stub, slow_scene());
  ASSERT_TRUE(wait_for_job(*stub, job, [](const v1::Job& j) { return j.progress().step() > 0; }));
  std::uint64_t cancelled = 0;
  ASSERT_TRUE(cancel(*stub, job, &cancelled).ok());
  EXPECT_EQ(cancelled, 1u);
  EXPECT_EQ(get_job(*stub, job).state(), v1::CANCELLED);
  // The worker learns it at its next heartbeat (every second here) and takes the next job.
  EXPECT_TRUE(wait_until([&] { return read_text(dir / "worker.log").find("cancelled") != std::string::npos; },
                         std::chrono::seconds(3)));
  const std::string next = submit(*stub, tiny_scene());
  EXPECT_TRUE(wait_for_job(*stub, next, [](const v1::Job& j) { return j.state() == v1::SUCCEEDED; },
                           std::chrono::seconds(20)));
  EXPECT_TRUE(result_files(server.data_dir()).size() == 1u) << "nothing stored for the cancelled job";
}

TEST(Service, WatchStreamsEveryFieldRowOfTheRunFile) {
  ScratchDir dir;
  Server server(dir / "data", {"--lease", "2"});  // heartbeats with rows every 0.5 s
  auto worker = start_worker(server.address(), dir / "worker.log");
  auto stub = server.client();
  const std::string job = submit(*stub, tiny_scene(0.3));

  v1::WatchRequest request;
  request.set_id(job);
  request.set_field_rows(true);
  grpc::ClientContext call;
  call.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  auto stream = stub->Watch(&call, request);
  std::vector<v1::FieldRow> rows;
  v1::WatchEvent event;
  while (stream->Read(&event)) rows.insert(rows.end(), event.field_rows().begin(), event.field_rows().end());
  ASSERT_TRUE(stream->Finish().ok());
  ASSERT_EQ(get_job(*stub, job).state(), v1::SUCCEEDED);

  const std::filesystem::path file = dir / "run.h5";
  std::ofstream(file, std::ios::binary) << download(*stub, job);
  const runfile::RunFile run(file);
  const runfile::TimeSeries packing_fraction = runfile::observable(runfile::kPackingFraction);
  const auto phi = run.read(packing_fraction.value());
  const auto mdot = run.read(runfile::observable(runfile::kSlabMassFlux).value());
  const auto times = run.read(packing_fraction.time());
  ASSERT_EQ(rows.size(), phi.shape.at(0)) << "one row per sample, none twice";
  const std::size_t slabs = phi.shape.at(1);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].sample(), i);
    EXPECT_EQ(rows[i].time(), times.values[i]);
    ASSERT_EQ(static_cast<std::size_t>(rows[i].packing_fraction_size()), slabs);
    for (std::size_t z = 0; z < slabs; ++z) {
      EXPECT_EQ(rows[i].packing_fraction(static_cast<int>(z)), phi.values[i * slabs + z]);
      EXPECT_EQ(rows[i].slab_mass_flux(static_cast<int>(z)), mdot.values[i * slabs + z]);
    }
  }
}

TEST(Service, WorkerWithTwoThreadsRunsTwoJobsAtOnce) {
  ScratchDir dir;
  Server server(dir / "data");
  auto worker = start_worker(server.address(), dir / "worker.log", {"--threads", "2"});
  auto stub = server.client();
  const std::string first = submit(*stub, slow_scene()), second = submit(*stub, tiny_scene(2.9));
  ASSERT_TRUE(wait_until(
      [&] { return get_job(*stub, first).state() == v1::RUNNING && get_job(*stub, second).state() == v1::RUNNING; },
      std::chrono::seconds(20)));
  EXPECT_EQ(get_job(*stub, first).worker_id(), get_job(*stub, second).worker_id());
  for (const std::string& id : {first, second}) {
    EXPECT_TRUE(cancel(*stub, id).ok());
  }
}

// A status's first detail as a Detail (empty when it has none of that type).
template <class Detail>
Detail detail_of(const grpc::Status& status) {
  google::rpc::Status details;
  Detail detail;
  if (details.ParseFromString(status.error_details()) && details.details_size() > 0) details.details(0).UnpackTo(&detail);
  return detail;
}

// The field of the first BadRequest violation in a status's details.
std::string violated_field(const grpc::Status& status) {
  const auto detail = detail_of<google::rpc::BadRequest>(status);
  return detail.field_violations_size() > 0 ? detail.field_violations(0).field() : "";
}

// The type of the first PreconditionFailure violation in a status's details.
std::string violated_precondition(const grpc::Status& status) {
  const auto detail = detail_of<google::rpc::PreconditionFailure>(status);
  return detail.violations_size() > 0 ? detail.violations(0).type() : "";
}

TEST(Service, BadRequestsAreRefusedWithTheirStatusAndLeaveTheDatabaseIntact) {
  ScratchDir dir;
  Server server(dir / "data", {"--max-attempts", "2"});
  auto stub = server.client();
  auto worker_stub = server.worker_client();

  v1::SubmitResponse submitted;
  grpc::Status status = stub->Submit(context().get(), v1::SubmitRequest(), &submitted);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(violated_field(status), "scene");

  v1::SubmitRequest bad_scene;
  *bad_scene.mutable_scene() = tiny_scene();
  bad_scene.mutable_scene()->mutable_pipe()->set_diameter_ratio(-1);
  status = stub->Submit(context().get(), bad_scene, &submitted);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(violated_field(status), "scene.pipe.diameter_ratio");

  v1::Job job;
  v1::GetJobRequest get;
  get.set_job_id("42");
  EXPECT_EQ(stub->GetJob(context().get(), get, &job).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  get.set_job_id("j999");
  EXPECT_EQ(stub->GetJob(context().get(), get, &job).error_code(), grpc::StatusCode::NOT_FOUND);

  v1::SubmitSweepRequest huge;
  ASSERT_TRUE(google::protobuf::TextFormat::ParseFromString(
      R"(base { pipe { diameter_ratio: 4 length: 0.01 } }
         axes { path: "seed" range { first: 1 count: 1000 } }
         axes { path: "particles.fill_fraction" range { first: 1 count: 1000 } })",
      huge.mutable_sweep()));
  v1::SubmitSweepResponse sweep_response;
  EXPECT_EQ(stub->SubmitSweep(context().get(), huge, &sweep_response).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);

  v1::SubmitSweepRequest bad_point;
  ASSERT_TRUE(google::protobuf::TextFormat::ParseFromString(
      R"(base { pipe { diameter_ratio: 4 length: 0.01 } run { duration: 0.002 } }
         axes { path: "particles.fill_fraction" values: [0.1, 0.9] })",
      bad_point.mutable_sweep()));
  status = stub->SubmitSweep(context().get(), bad_point, &sweep_response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(violated_field(status).find("particles.fill_fraction=0.9"), std::string::npos) << violated_field(status);
  EXPECT_EQ(list_jobs(*stub).size(), 0u) << "a bad sweep queues nothing";

  v1::SubmitRequest oversized;
  *oversized.mutable_scene() = tiny_scene();
  for (int i = 0; i < 200000; ++i) {  // 6 MB, over gRPC's 4 MiB limit
    auto* body = oversized.mutable_scene()->mutable_particles()->add_bodies();
    body->mutable_position()->set_x(0.001 + 1e-9 * i);
    body->mutable_position()->set_y(0.001);
    body->mutable_position()->set_z(0.001);
  }
  EXPECT_EQ(stub->Submit(context().get(), oversized, &submitted).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);

  v1::ListJobsRequest list;
  list.set_page_size(20000);
  v1::ListJobsResponse listed;
  EXPECT_EQ(stub->ListJobs(context().get(), list, &listed).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  list.set_page_size(10);
  list.set_page_token("not a token");
  EXPECT_EQ(stub->ListJobs(context().get(), list, &listed).error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  // A queued job: no result yet, cannot be retried; a worker with a stale token is refused.
  const std::string queued = submit(*stub, tiny_scene());
  v1::GetResultRequest result;
  result.set_job_id(queued);
  auto result_call = context();
  v1::ResultChunk chunk;
  auto reader = stub->GetResult(result_call.get(), result);
  while (reader->Read(&chunk)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  v1::RetryRequest retry;
  retry.set_id(queued);
  v1::RetryResponse retried;
  EXPECT_EQ(stub->Retry(context().get(), retry, &retried).error_code(), grpc::StatusCode::FAILED_PRECONDITION);

  // A worker of other code, for which nothing waits, is told what the queue waits for.
  v1::ClaimRequest claim;
  claim.set_worker_id("test");
  claim.set_code_version("0.0.0-other");
  v1::ClaimResponse claimed;
  status = worker_stub->Claim(context().get(), claim, &claimed);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(violated_precondition(status), "CODE_VERSION");
  const std::string server_code(code_identity());
  EXPECT_NE(status.error_message().find("the worker runs code 0.0.0-other and no job waits for it: 1 queued job "
                                        "waits for code " + server_code + " (this server's)"),
            std::string::npos)
      << status.error_message();
  claim.set_code_version("");
  EXPECT_EQ(worker_stub->Claim(context().get(), claim, &claimed).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  claim.set_code_version(server_code);
  ASSERT_TRUE(worker_stub->Claim(context().get(), claim, &claimed).ok());
  ASSERT_EQ(claimed.assignment().job_id(), queued);
  v1::HeartbeatRequest heartbeat;
  heartbeat.set_job_id(queued);
  heartbeat.set_attempt_token("not-the-token");
  v1::HeartbeatResponse beat;
  EXPECT_EQ(worker_stub->Heartbeat(context().get(), heartbeat, &beat).error_code(), grpc::StatusCode::ABORTED);

  // Uploads: without a header, with chunks out of order, with a wrong digest; none commits.
  const auto upload = [&](const std::vector<v1::UploadRequest>& messages) {
    v1::UploadResponse response;
    auto call = context();
    auto writer = worker_stub->Upload(call.get(), &response);
    for (const auto& message : messages) writer->Write(message);
    writer->WritesDone();
    return writer->Finish();
  };
  v1::UploadRequest header, chunk_at_5, end;
  header.mutable_header()->set_job_id(queued);
  header.mutable_header()->set_attempt_token(claimed.assignment().attempt_token());
  chunk_at_5.mutable_result_chunk()->set_offset(5);
  chunk_at_5.mutable_result_chunk()->set_data("bytes");
  end.mutable_end()->mutable_summary()->set_steps(1);
  end.mutable_end()->set_result_size(5);
  end.mutable_end()->set_result_digest(1);
  EXPECT_EQ(upload({end}).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(upload({header, chunk_at_5, end}).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  v1::UploadRequest chunk_at_0 = chunk_at_5;
  chunk_at_0.mutable_result_chunk()->set_offset(0);
  EXPECT_EQ(upload({header, chunk_at_0, end}).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  v1::UploadRequest no_outcome;  // a whole file with its digest, but neither summary nor failure
  no_outcome.mutable_end()->set_result_size(5);
  no_outcome.mutable_end()->set_result_digest(fnv1a64("bytes"));
  EXPECT_EQ(upload({header, chunk_at_0, no_outcome}).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(get_job(*stub, queued).state(), v1::RUNNING);
  EXPECT_TRUE(result_files(server.data_dir()).empty()) << "refused uploads leave no file";

  // A worker error is retried up to --max-attempts, then the job fails with the reason.
  v1::UploadRequest worker_error;
  worker_error.mutable_end()->mutable_failure()->set_kind(v1::WORKER_ERROR);
  worker_error.mutable_end()->mutable_failure()->set_message("disk full");
  EXPECT_TRUE(upload({header, worker_error}).ok());
  EXPECT_EQ(get_job(*stub, queued).state(), v1::QUEUED);
  ASSERT_TRUE(worker_stub->Claim(context().get(), claim, &claimed).ok());
  header.mutable_header()->set_attempt_token(claimed.assignment().attempt_token());
  EXPECT_TRUE(upload({header, worker_error}).ok());
  const v1::Job failed = get_job(*stub, queued);
  EXPECT_EQ(failed.state(), v1::FAILED);
  EXPECT_EQ(failed.failure().message(), "disk full");
  EXPECT_EQ(failed.attempts(), 2u);
  EXPECT_EQ(cancel(*stub, queued).error_code(), grpc::StatusCode::FAILED_PRECONDITION);

  server.stop();
  expect_database_intact(server.data_dir());
}

// The queue an upgraded server finds: a job of the old code runs only on a worker of that code, which is
// served while jobs of its code are queued or running and then told what the queue waits for.
TEST(Service, AWorkerOfOldCodeDrainsTheJobsOfItsCodeAndIsThenToldWhatWaits) {
  ScratchDir dir;
  const std::filesystem::path data = dir / "data";
  std::filesystem::create_directories(data);
  {
    auto store = server::JobStore::open(data / "pipeflow.db", {});
    ASSERT_TRUE(store.ok()) << store.status().message();
    const std::string scene = scene::print_scene(tiny_scene());
    const server::SceneToRun old_job{.text = scene, .resolved_text = scene, .code_version = "0.0.9-old", .hash = 1};
    ASSERT_TRUE(store->submit(old_job, std::nullopt, false, server::Timestamp{}).ok());
  }
  Server server(data);
  const std::string server_code(code_identity());
  EXPECT_NE(server.log().find("1 queued job waits for code 0.0.9-old, not this server's " + server_code),
            std::string::npos)
      << server.log();
  auto stub = server.client();
  auto worker_stub = server.worker_client();

  v1::ClaimRequest old_worker;
  old_worker.set_worker_id("old");
  old_worker.set_code_version("0.0.9-old");
  v1::ClaimResponse old_claim;
  ASSERT_TRUE(worker_stub->Claim(context().get(), old_worker, &old_claim).ok());
  ASSERT_TRUE(old_claim.has_assignment());
  const std::string old_job = old_claim.assignment().job_id();
  EXPECT_EQ(get_job(*stub, old_job).code_version(), "0.0.9-old");
  const std::string new_job = submit(*stub, tiny_scene());
  EXPECT_EQ(get_job(*stub, new_job).code_version(), server_code);

  // Its job running, the old worker is still served, but not with the new job.
  v1::ClaimResponse nothing;
  ASSERT_TRUE(worker_stub->Claim(context(std::chrono::seconds(2)).get(), old_worker, &nothing).ok());
  EXPECT_FALSE(nothing.has_assignment());
  ASSERT_TRUE(cancel(*stub, old_job).ok());
  const grpc::Status refused = worker_stub->Claim(context().get(), old_worker, &nothing);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(violated_precondition(refused), "CODE_VERSION");
  EXPECT_NE(refused.error_message().find("the worker runs code 0.0.9-old and no job waits for it: 1 queued job "
                                         "waits for code " + server_code + " (this server's)"),
            std::string::npos)
      << refused.error_message();

  v1::ClaimRequest new_worker;
  new_worker.set_worker_id("new");
  new_worker.set_code_version(server_code);
  v1::ClaimResponse new_claim;
  ASSERT_TRUE(worker_stub->Claim(context().get(), new_worker, &new_claim).ok());
  EXPECT_EQ(new_claim.assignment().job_id(), new_job);
}

// What a QuotaFailure names, the subject of its first violation.
std::string quota_subject(const grpc::Status& status) {
  const auto detail = detail_of<google::rpc::QuotaFailure>(status);
  return detail.violations_size() > 0 ? detail.violations(0).subject() : "";
}

// An Upload call of one attempt, its messages written one by one.
struct OpenUpload {
  std::unique_ptr<grpc::ClientContext> call = context();
  v1::UploadResponse response;
  std::unique_ptr<grpc::ClientWriter<v1::UploadRequest>> writer;
  OpenUpload(v1::Worker::Stub& stub, const v1::Assignment& assignment) : writer(stub.Upload(call.get(), &response)) {
    v1::UploadRequest header;
    header.mutable_header()->set_job_id(assignment.job_id());
    header.mutable_header()->set_attempt_token(assignment.attempt_token());
    writer->Write(header);
  }
  grpc::Status finish(const std::vector<v1::UploadRequest>& messages) {
    for (const auto& message : messages) writer->Write(message);
    writer->WritesDone();
    return writer->Finish();
  }
};

v1::UploadRequest chunk_of(const std::string& bytes) {
  v1::UploadRequest chunk;
  chunk.mutable_result_chunk()->set_offset(0);
  chunk.mutable_result_chunk()->set_data(bytes);
  return chunk;
}

v1::UploadRequest summary_end(const std::string& bytes) {
  v1::UploadRequest end;
  end.mutable_end()->mutable_summary()->set_steps(1);
  end.mutable_end()->set_result_size(bytes.size());
  end.mutable_end()->set_result_digest(fnv1a64(bytes));
  return end;
}

v1::Assignment claim_one(v1::Worker::Stub& stub) {
  v1::ClaimRequest claim;
  claim.set_worker_id("test");
  claim.set_code_version(std::string(code_identity()));
  v1::ClaimResponse claimed;
  EXPECT_TRUE(stub.Claim(context().get(), claim, &claimed).ok());
  return claimed.assignment();
}

TEST(Service, EveryFieldOverItsSizeLimitIsRefusedNamingIt) {
  ScratchDir dir;
  Server server(dir / "data", {"--max-result-size", "1000"});
  auto stub = server.client();
  auto worker_stub = server.worker_client();

  v1::ClaimRequest claim;
  claim.set_worker_id(std::string(3'500'000, 'w'));
  claim.set_code_version(std::string(code_identity()));
  v1::ClaimResponse claimed;
  grpc::Status status = worker_stub->Claim(context().get(), claim, &claimed);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(violated_field(status), "worker_id");
  claim.set_worker_id("test");
  claim.set_code_version(std::string(300, 'c'));
  EXPECT_EQ(violated_field(worker_stub->Claim(context().get(), claim, &claimed)), "code_version");

  v1::Job job;
  v1::GetJobRequest get;
  get.set_job_id(std::string(1'000'000, 'j'));
  status = stub->GetJob(context().get(), get, &job);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_LT(status.error_message().size(), 200u) << "the id is not echoed";

  v1::SubmitSweepRequest sweep;
  ASSERT_TRUE(google::protobuf::TextFormat::ParseFromString(
      R"(base { pipe { diameter_ratio: 4 length: 0.01 } run { duration: 0.002 } })", sweep.mutable_sweep()));
  v1::SweepAxis& axis = *sweep.mutable_sweep()->add_axes();
  axis.set_path("run.startup");
  axis.add_text_values(std::string(5000, ' ') + "{duration: 0.3}");
  v1::SubmitSweepResponse swept;
  EXPECT_EQ(violated_field(stub->SubmitSweep(context().get(), sweep, &swept)), "sweep.axes[0].text_values[0]");

  const std::string queued = submit(*stub, tiny_scene());
  const v1::Assignment assignment = claim_one(*worker_stub);
  ASSERT_EQ(assignment.job_id(), queued);
  const std::string bytes = "an HDF5 file";
  v1::UploadRequest long_summary = summary_end(bytes);
  long_summary.mutable_end()->mutable_summary()->add_effects(std::string(70'000, 'e'));
  EXPECT_EQ(violated_field(OpenUpload(*worker_stub, assignment).finish({chunk_of(bytes), long_summary})),
            "end.summary");
  v1::UploadRequest long_failure;
  long_failure.mutable_end()->mutable_failure()->set_kind(v1::WORKER_ERROR);
  long_failure.mutable_end()->mutable_failure()->set_message(std::string(17'000, 'f'));
  EXPECT_EQ(violated_field(OpenUpload(*worker_stub, assignment).finish({long_failure})), "end.failure.message");
  const std::string large(1001, 'x');  // over --max-result-size
  status = OpenUpload(*worker_stub, assignment).finish({chunk_of(large), summary_end(large)});
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(quota_subject(status), "result_chunk");
  v1::ReleaseRequest release;
  release.set_job_id(queued);
  release.set_attempt_token(assignment.attempt_token());
  release.set_reason(std::string(2000, 'r'));
  v1::ReleaseResponse released;
  EXPECT_EQ(violated_field(worker_stub->Release(context().get(), release, &released)), "reason");

  EXPECT_EQ(get_job(*stub, queued).state(), v1::RUNNING) << "nothing refused changed the job";
  EXPECT_TRUE(result_files(server.data_dir()).empty()) << "refused uploads leave no file";
  const std::vector<v1::Job> listed = list_jobs(*stub);
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_EQ(listed[0].worker_id(), "test");
}

TEST(Service, TwoRacingUploadsOfOneResultLeaveOneFile) {
  ScratchDir dir;
  Server server(dir / "data");
  auto stub = server.client();
  auto worker_stub = server.worker_client();
  const std::string job = submit(*stub, tiny_scene());
  const v1::Assignment assignment = claim_one(*worker_stub);
  ASSERT_EQ(assignment.job_id(), job);
  // A worker's retried upload while its first is still in flight: both have written their file before
  // either commits.
  const std::string bytes = "an HDF5 file";
  OpenUpload first(*worker_stub, assignment), second(*worker_stub, assignment);
  first.writer->Write(chunk_of(bytes));
  second.writer->Write(chunk_of(bytes));
  ASSERT_TRUE(wait_until([&] { return result_files(server.data_dir()).size() == 2; }, std::chrono::seconds(10)))
      << "both uploads have their partial file";
  EXPECT_TRUE(first.finish({summary_end(bytes)}).ok());
  EXPECT_TRUE(second.finish({summary_end(bytes)}).ok());
  EXPECT_TRUE(second.response.committed());
  EXPECT_EQ(get_job(*stub, job).state(), v1::SUCCEEDED);
  const std::vector<std::filesystem::path> files = result_files(server.data_dir());
  ASSERT_EQ(files.size(), 1u) << "the loser's file is removed";
  EXPECT_EQ(read_text(files[0]), bytes);
  EXPECT_EQ(download(*stub, job), bytes);
}

TEST(Service, WatchTellsWhichRowsTheServerHoldsNoLonger) {
  ScratchDir dir;
  Server server(dir / "data", {"--live-rows-per-job", "1", "--lease", "2"});
  auto worker = start_worker(server.address(), dir / "worker.log");
  auto stub = server.client();
  v1::Scene scene = tiny_scene(30.0);  // running still while it is watched; cancelled at the end
  scene.mutable_measure()->set_slabs(2000);  // rows of 32 kB: the window holds about 32 of them
  const std::string job = submit(*stub, scene);
  ASSERT_TRUE(wait_until([&] { return get_job(*stub, job).progress().simulated_time() > 0.1; },
                         std::chrono::seconds(60)));  // 500 rows made (one per 0.2 ms)

  // The rows reach the server on the worker's upload stream, which may lag its heartbeats on a busy
  // machine: watch again until the server holds more rows than its window.
  v1::WatchRequest request;
  request.set_id(job);
  request.set_field_rows(true);
  std::optional<v1::FieldRowsGone> gone;
  std::vector<v1::FieldRow> rows;
  for (int attempt = 0; attempt < 20 && !gone; ++attempt) {
    if (attempt > 0) std::this_thread::sleep_for(std::chrono::milliseconds(500));
    grpc::ClientContext call;
    call.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    auto stream = stub->Watch(&call, request);
    v1::WatchEvent event;
    rows.clear();
    while (rows.empty() && stream->Read(&event)) {
      if (event.has_field_rows_gone()) gone = event.field_rows_gone();
      rows.insert(rows.end(), event.field_rows().begin(), event.field_rows().end());
    }
    call.TryCancel();
  }
  ASSERT_TRUE(gone.has_value()) << "the first rows are no longer held";
  EXPECT_EQ(gone->first(), 0u);
  EXPECT_GT(gone->count(), 0u);
  EXPECT_NE(gone->reason().find("--live-rows-per-job"), std::string::npos) << gone->reason();
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.front().sample(), gone->count()) << "the rows go on after those gone";
  EXPECT_LE(rows.size() * rows.front().ByteSizeLong(), std::size_t{1} << 20) << "at most the window";
  EXPECT_TRUE(cancel(*stub, job).ok());
}

TEST(Service, TenThousandJobSweepIsSubmittedAndListed) {
  ScratchDir dir;
  Server server(dir / "data");
  auto stub = server.client();
  const std::string sweep = submit_sweep(*stub, R"(
      base { pipe { diameter_ratio: 4 length: 0.01 } run { duration: 0.002 } }
      axes { path: "particles.fill_fraction" values: [0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55] }
      axes { path: "seed" range { first: 1 count: 1000 } })");
  const std::vector<v1::Job> jobs = list_jobs(*stub, sweep);
  ASSERT_EQ(jobs.size(), 10000u);
  std::set<std::string> ids;
  for (const v1::Job& job : jobs) {
    ids.insert(job.id());
    EXPECT_EQ(job.state(), v1::QUEUED);
  }
  EXPECT_EQ(ids.size(), 10000u);
  EXPECT_EQ(jobs.back().sweep_point(), 9999u);
}

}  // namespace
}  // namespace pipeflow::testing
