#include "pipeflow_service.h"

#include <google/protobuf/text_format.h>
#include <google/protobuf/util/time_util.h>

#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <thread>
#include <variant>

#include "job_messages.h"
#include "result_file.h"
#include "rpc_status.h"
#include "runfile/h5md_format.h"
#include "runfile/run_file.h"
#include "scene/scene_file.h"
#include "scene/scene_preparation.h"
#include "study_fits.h"
#include "sweep.h"

namespace pipeflow::server {
namespace {

constexpr std::uint32_t kDefaultPageSize = 1000;
constexpr std::uint32_t kMaxPageSize = 10000;
constexpr int kWatchEventJobs = 1000;
constexpr auto kWatchKeepalive = std::chrono::seconds(10);
constexpr std::size_t kWatchEventBytes = 1 << 20;

using JobOrSweep = std::variant<JobId, SweepId>;

std::optional<JobState> to_state(v1::JobState state) {
  switch (state) {
    case v1::QUEUED: return JobState::queued;
    case v1::RUNNING: return JobState::running;
    case v1::SUCCEEDED: return JobState::succeeded;
    case v1::FAILED: return JobState::failed;
    case v1::CANCELLED: return JobState::cancelled;
    default: return std::nullopt;
  }
}

// Every job of a sweep, fetched in pages so that the store is not held for long.
Result<std::vector<Job>> sweep_jobs(Coordinator& coordinator, SweepId sweep) {
  std::vector<Job> jobs;
  for (;;) {
    PIPEFLOW_ASSIGN_OR_RETURN(auto page, coordinator.with_store([&](JobStore& store, Timestamp) {
      return store.list({.sweep = sweep, .limit = kMaxPageSize, .offset = static_cast<std::int64_t>(jobs.size())});
    }));
    jobs.insert(jobs.end(), std::make_move_iterator(page.begin()), std::make_move_iterator(page.end()));
    if (page.size() < kMaxPageSize) return jobs;
  }
}

v1::SweepCounts counts(const std::vector<Job>& jobs) {
  std::array<std::uint64_t, kJobStateCount> in{};
  for (const Job& job : jobs) ++in[static_cast<int>(job.state)];
  v1::SweepCounts counts;
  counts.set_queued(in[static_cast<int>(JobState::queued)]);
  counts.set_running(in[static_cast<int>(JobState::running)]);
  counts.set_succeeded(in[static_cast<int>(JobState::succeeded)]);
  counts.set_failed(in[static_cast<int>(JobState::failed)]);
  counts.set_cancelled(in[static_cast<int>(JobState::cancelled)]);
  return counts;
}

// The samples of mdot(t, z = 0) from the settle time on in a run file (as its summary's statistics).
void append_flux_z0_samples(const std::filesystem::path& file, std::vector<double>& samples) {
  const runfile::RunFile run(file);
  const runfile::TimeSeries flux = runfile::observable(runfile::kMassFluxZ0);
  const auto times = run.read(flux.time()).values;
  const auto values = run.read(flux.value()).values;
  const double settle_time = run.read(runfile::derived_value("settle_time")).values.at(0);
  for (std::size_t i = 0; i < values.size() && i < times.size(); ++i)
    if (times[i] >= settle_time) samples.push_back(values[i]);
}

v1::Estimate estimate(const std::vector<double>& values) {
  v1::Estimate result;
  if (values.empty()) return result;
  double mean = 0;
  for (double v : values) mean += v;
  mean /= static_cast<double>(values.size());
  double squares = 0;
  for (double v : values) squares += (v - mean) * (v - mean);
  result.set_mean(mean);
  if (values.size() > 1)
    result.set_standard_error(std::sqrt(squares / static_cast<double>(values.size() - 1) /
                                        static_cast<double>(values.size())));
  return result;
}

}  // namespace

v1::Job PipeflowService::message(const Job& job, bool with_scenes) const {
  const CoordinatorOptions& options = coordinator_.options();
  return to_message(job, coordinator_.live(),
                    {.with_scenes = with_scenes,
                     .data_dir = options.data_dir,
                     .max_attempts = options.store.max_attempts,
                     .code_version = options.code_version});
}

grpc::Status PipeflowService::Submit(grpc::ServerContext* context, const v1::SubmitRequest* request,
                                     v1::SubmitResponse* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::pipeflow);
  if (!request->has_scene()) return invalid_argument("scene", "is missing");
  scene::PreparedScene prepared;
  try {
    prepared = scene::prepare_scene(request->scene());
  } catch (const scene::SceneError& e) {
    return invalid_argument(e.problems(), "scene.");
  }
  SceneToRun scene;
  scene.text = scene::print_scene(request->scene());
  scene.hash = hash_to_text(canonical_scene_hash(prepared.resolved, coordinator_.options().code_version));
  auto submitted = coordinator_.with_store([&](JobStore& store, Timestamp now) {
    return store.submit(scene, std::nullopt, request->force(), now);
  });
  if (!submitted.ok()) return to_grpc(submitted.status(), "scene");
  if (!submitted->reused) coordinator_.job_queued();
  *response->mutable_job() = message(submitted->job, true);
  response->set_reused(submitted->reused);
  return grpc::Status::OK;
}

grpc::Status PipeflowService::SubmitSweep(grpc::ServerContext* context, const v1::SubmitSweepRequest* request,
                                          v1::SubmitSweepResponse* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::pipeflow);
  if (!request->has_sweep()) return invalid_argument("sweep", "is missing");
  std::vector<SweepPoint> points;
  try {
    points = expand_sweep(request->sweep());
  } catch (const SweepTooLargeError& e) {
    return resource_exhausted("sweep points", e.what());
  } catch (const SweepError& e) {
    return invalid_argument(e.problems(), "sweep.");
  }
  const std::string& code_version = coordinator_.options().code_version;
  std::vector<SceneToRun> scenes;
  scenes.reserve(points.size());
  for (const SweepPoint& point : points) {
    scenes.push_back({scene::print_scene(point.scene), hash_to_text(canonical_scene_hash(point.resolved, code_version)),
                      static_cast<std::int64_t>(point.index), to_text(point.values)});
  }
  std::string spec_text;
  google::protobuf::TextFormat::PrintToString(request->sweep(), &spec_text);
  auto created = coordinator_.with_store([&](JobStore& store, Timestamp now) {
    return store.create_sweep(spec_text, scenes, request->force(), now);
  });
  if (!created.ok()) return to_grpc(created.status(), "sweep");
  coordinator_.job_queued();
  response->set_sweep_id(to_string(created->id));
  response->set_jobs(created->job_count());
  response->set_reused(created->jobs_in(JobState::succeeded));
  return grpc::Status::OK;
}

grpc::Status PipeflowService::ListJobs(grpc::ServerContext* context, const v1::ListJobsRequest* request,
                                       v1::ListJobsResponse* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::pipeflow);
  JobFilter filter;
  if (!request->sweep_id().empty()) {
    const auto sweep = sweep_id_field(request->sweep_id(), "sweep_id");
    if (const auto* error = std::get_if<grpc::Status>(&sweep)) return *error;
    filter.sweep = std::get<SweepId>(sweep);
  }
  if (request->state() != v1::JOB_STATE_UNSPECIFIED) {
    filter.state = to_state(request->state());
    if (!filter.state) return invalid_argument("state", "is " + std::to_string(request->state()) + ": no such state");
  }
  if (request->page_size() > kMaxPageSize)
    return invalid_argument("page_size", "is " + std::to_string(request->page_size()) + "; at most 10000");
  filter.limit = request->page_size() == 0 ? kDefaultPageSize : request->page_size();
  if (!request->page_token().empty()) {
    std::size_t parsed = 0;
    try {
      filter.offset = std::stoll(request->page_token(), &parsed);
    } catch (const std::exception&) {
      parsed = 0;
    }
    if (parsed != request->page_token().size() || filter.offset < 0)
      return invalid_argument("page_token", "is not one this server gave");
  }
  auto jobs = coordinator_.with_store([&](JobStore& store, Timestamp) -> Result<std::vector<Job>> {
    if (filter.sweep) PIPEFLOW_RETURN_IF_ERROR(store.get(*filter.sweep));
    return store.list(filter);
  });
  if (!jobs.ok()) return to_grpc(jobs.status(), request->sweep_id());
  for (const Job& job : *jobs) *response->add_jobs() = message(job, false);
  if (static_cast<std::int64_t>(jobs->size()) == filter.limit)
    response->set_next_page_token(std::to_string(filter.offset + filter.limit));
  return grpc::Status::OK;
}

grpc::Status PipeflowService::GetJob(grpc::ServerContext* context, const v1::GetJobRequest* request,
                                     v1::Job* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::pipeflow);
  const auto id = job_id_field(request->job_id(), "job_id");
  if (const auto* error = std::get_if<grpc::Status>(&id)) return *error;
  auto job = coordinator_.with_store([&](JobStore& store, Timestamp) { return store.get(std::get<JobId>(id)); });
  if (!job.ok()) return to_grpc(job.status(), request->job_id());
  *response = message(*job, true);
  return grpc::Status::OK;
}

grpc::Status PipeflowService::Cancel(grpc::ServerContext* context, const v1::CancelRequest* request,
                                     v1::CancelResponse* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::pipeflow);
  auto cancelled = change_jobs(request->id(), JobState::cancelled, &JobStore::cancel, &JobStore::cancel);
  if (auto* error = std::get_if<grpc::Status>(&cancelled)) return *error;
  if (const auto job = parse_job_id(request->id())) coordinator_.live().finish(*job);
  response->set_cancelled(std::get<std::int64_t>(cancelled));
  return grpc::Status::OK;
}

grpc::Status PipeflowService::Retry(grpc::ServerContext* context, const v1::RetryRequest* request,
                                    v1::RetryResponse* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::pipeflow);
  auto requeued = change_jobs(request->id(), JobState::queued, &JobStore::retry, &JobStore::retry);
  if (auto* error = std::get_if<grpc::Status>(&requeued)) return *error;
  coordinator_.job_queued();
  response->set_requeued(std::get<std::int64_t>(requeued));
  return grpc::Status::OK;
}

std::variant<std::int64_t, grpc::Status> PipeflowService::change_jobs(const std::string& id, JobState entered,
                                                                      JobChange job_change, SweepChange sweep_change) {
  const auto parsed = job_or_sweep_id_field(id, "id");
  if (const auto* error = std::get_if<grpc::Status>(&parsed)) return *error;
  const JobOrSweep target = std::get<JobOrSweep>(parsed);
  auto changed = coordinator_.with_store([&](JobStore& store, Timestamp now) -> Result<std::int64_t> {
    if (const auto* job = std::get_if<JobId>(&target)) {
      PIPEFLOW_RETURN_IF_ERROR((store.*job_change)(*job, now));
      return 1;
    }
    const SweepId sweep = std::get<SweepId>(target);
    PIPEFLOW_ASSIGN_OR_RETURN(const Sweep before, store.get(sweep));
    PIPEFLOW_ASSIGN_OR_RETURN(const Sweep after, (store.*sweep_change)(sweep, now));
    return after.jobs_in(entered) - before.jobs_in(entered);
  });
  if (!changed.ok()) return to_grpc(changed.status(), id);
  return *changed;
}

grpc::Status PipeflowService::GetResult(grpc::ServerContext* context, const v1::GetResultRequest* request,
                                        grpc::ServerWriter<v1::ResultChunk>* writer) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::pipeflow);
  const auto id = job_id_field(request->job_id(), "job_id");
  if (const auto* error = std::get_if<grpc::Status>(&id)) return *error;
  auto job = coordinator_.with_store([&](JobStore& store, Timestamp) { return store.get(std::get<JobId>(id)); });
  if (!job.ok()) return to_grpc(job.status(), request->job_id());
  if (!job->result_path) {
    return failed_precondition("STATE", request->job_id(),
                               "job " + request->job_id() + " is " + std::string(to_string(job->state)) +
                                   " and has no result file");
  }
  std::ifstream file(coordinator_.options().data_dir / *job->result_path, std::ios::binary);
  if (!file) return internal_error("the result file of " + request->job_id() + " is missing: " + *job->result_path);
  std::string buffer(kMaxResultChunkBytes, '\0');
  v1::ResultChunk chunk;
  std::uint64_t offset = 0;
  while (file.read(buffer.data(), static_cast<std::streamsize>(buffer.size())) || file.gcount() > 0) {
    chunk.set_offset(offset);
    chunk.set_data(buffer.data(), static_cast<std::size_t>(file.gcount()));
    offset += static_cast<std::uint64_t>(file.gcount());
    if (context->IsCancelled() || !writer->Write(chunk)) return grpc::Status::CANCELLED;
  }
  return grpc::Status::OK;
}

grpc::Status PipeflowService::GetStudy(grpc::ServerContext* context, const v1::GetStudyRequest* request,
                                       v1::Study* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::pipeflow);
  const auto id = sweep_id_field(request->sweep_id(), "sweep_id");
  if (const auto* error = std::get_if<grpc::Status>(&id)) return *error;
  const SweepId sweep = std::get<SweepId>(id);
  auto found = coordinator_.with_store([&](JobStore& store, Timestamp) { return store.get(sweep); });
  if (!found.ok()) return to_grpc(found.status(), request->sweep_id());
  auto jobs = sweep_jobs(coordinator_, sweep);
  if (!jobs.ok()) return to_grpc(jobs.status(), request->sweep_id());

  // One row per point of the non-seed axes, in point order; the seeds are the runs of a row.
  struct Runs {
    v1::StudyRow row;
    std::vector<double> mass_flux, velocity, sigma, wall_time;
    int jammed = 0;
    std::string scene_text;  // of its first run: the rows' runs differ in the seed only
    std::vector<std::optional<double>> jam_times;
    std::vector<std::string> result_paths;
  };
  std::vector<Runs> rows;
  std::map<std::string, std::size_t> row_of_point;
  response->set_sweep_id(request->sweep_id());
  for (const Job& job : *jobs) {
    std::vector<v1::AxisValue> parameters = axis_values_from_text(job.point_values);
    std::erase_if(parameters, [](const v1::AxisValue& value) { return value.path() == "seed"; });
    if (rows.empty())
      for (const v1::AxisValue& value : parameters) response->add_parameters(value.path());
    const auto [entry, is_new] = row_of_point.try_emplace(to_text(parameters), rows.size());
    if (is_new) {
      Runs& runs = rows.emplace_back();
      for (v1::AxisValue& value : parameters) *runs.row.add_point_values() = std::move(value);
      runs.scene_text = job.scene_text;
    }
    Runs& runs = rows[entry->second];
    runs.row.set_runs(runs.row.runs() + 1);
    const std::optional<v1::RunSummary> summary = summary_of(job);
    if (job.state != JobState::succeeded || !summary) continue;
    runs.row.set_succeeded(runs.row.succeeded() + 1);
    runs.mass_flux.push_back(summary->mass_flux());
    runs.velocity.push_back(summary->mean_axial_velocity());
    runs.sigma.push_back(summary->mass_flux_z0_sigma());
    runs.wall_time.push_back(summary->wall_time());
    runs.jammed += summary->jammed();
    runs.jam_times.push_back(summary->has_jam_time() ? std::optional(summary->jam_time()) : std::nullopt);
    if (job.result_path) runs.result_paths.push_back(*job.result_path);
  }
  for (Runs& runs : rows) {
    *runs.row.mutable_mass_flux() = estimate(runs.mass_flux);
    *runs.row.mutable_mean_axial_velocity() = estimate(runs.velocity);
    *runs.row.mutable_mass_flux_z0_sigma() = estimate(runs.sigma);
    *runs.row.mutable_wall_time() = estimate(runs.wall_time);
    if (runs.row.succeeded() > 0) runs.row.set_jammed_fraction(static_cast<double>(runs.jammed) / runs.row.succeeded());
    *response->add_rows() = std::move(runs.row);
  }
  if (request->fit() == v1::NO_FIT) return grpc::Status::OK;
  try {
    std::vector<StudyPoint> points;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const v1::Scene given = scene::parse_scene(rows[i].scene_text, request->sweep_id(), false);
      points.push_back(describe_point(response->rows(static_cast<int>(i)), scene::prepare_scene(given).resolved));
      points.back().jam_times = std::move(rows[i].jam_times);
      if (request->fit() == v1::LOGNORMAL)
        for (const std::string& path : rows[i].result_paths)
          append_flux_z0_samples(coordinator_.options().data_dir / path, points.back().flux_z0_samples);
    }
    for (v1::FitResult& fit : fit_study(request->fit(), points)) *response->add_fits() = std::move(fit);
  } catch (const fits::FitError& e) {
    return failed_precondition("FIT", request->sweep_id(), std::string(v1::StudyFit_Name(request->fit())) + ": " + e.what());
  } catch (const scene::SceneError& e) {
    return internal_error(std::string("a stored scene no longer loads: ") + e.what());
  } catch (const std::exception& e) {  // a result file that does not read, or lacks a dataset
    return internal_error(std::string("a stored result file does not read: ") + e.what());
  }
  return grpc::Status::OK;
}

grpc::Status PipeflowService::Watch(grpc::ServerContext* context, const v1::WatchRequest* request,
                                    grpc::ServerWriter<v1::WatchEvent>* writer) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::pipeflow);
  const auto parsed = job_or_sweep_id_field(request->id(), "id");
  if (const auto* error = std::get_if<grpc::Status>(&parsed)) return *error;
  const JobOrSweep id = std::get<JobOrSweep>(parsed);
  if (request->field_rows() && !std::holds_alternative<JobId>(id))
    return invalid_argument("field_rows", "is for watching one job, not a sweep");
  const auto* sweep = std::get_if<SweepId>(&id);
  if (sweep) {  // a sweep's jobs are listed below; an unknown sweep would list none
    auto found = coordinator_.with_store([&](JobStore& store, Timestamp) { return store.get(*sweep); });
    if (!found.ok()) return to_grpc(found.status(), request->id());
  }

  std::map<JobId, std::string> last_sent;  // each job as last sent, serialized, to send only changes
  std::uint64_t rows_sent = 0;
  auto last_event = std::chrono::steady_clock::now();
  for (bool first = true;; first = false) {
    auto jobs = sweep ? sweep_jobs(coordinator_, *sweep)
                      : coordinator_.with_store([&](JobStore& store, Timestamp) -> Result<std::vector<Job>> {
                          PIPEFLOW_ASSIGN_OR_RETURN(auto one, store.get(std::get<JobId>(id)));
                          return std::vector<Job>{std::move(one)};
                        });
    if (!jobs.ok()) return to_grpc(jobs.status(), request->id());

    std::vector<v1::WatchEvent> events(1);
    *events[0].mutable_time() = google::protobuf::util::TimeUtil::GetCurrentTime();
    bool all_finished = true;
    for (const Job& job : *jobs) {
      all_finished = all_finished && is_finished(job.state);
      v1::Job current = message(job, false);
      std::string serialized = current.SerializeAsString();
      std::string& sent = last_sent[job.id];
      if (sent == serialized) continue;
      sent = std::move(serialized);
      if (events.back().jobs_size() == kWatchEventJobs) events.emplace_back().mutable_time()->CopyFrom(events[0].time());
      *events.back().add_jobs() = std::move(current);
    }
    if (sweep) *events[0].mutable_counts() = counts(*jobs);
    if (request->field_rows()) {
      // At most about 1 MiB of rows an event, below gRPC's default message limit of 4 MiB.
      std::size_t bytes = 0;
      for (v1::FieldRow& row : coordinator_.live().rows_from(std::get<JobId>(id), rows_sent)) {
        bytes += row.ByteSizeLong();
        if (bytes > kWatchEventBytes && events.back().field_rows_size() > 0) {
          events.emplace_back().mutable_time()->CopyFrom(events[0].time());
          bytes = row.ByteSizeLong();
        }
        *events.back().add_field_rows() = std::move(row);
        ++rows_sent;
      }
    }
    const bool changed = events.size() > 1 || events[0].jobs_size() > 0 || events[0].field_rows_size() > 0;
    // An event at least every kWatchKeepalive, so that a watcher can tell a quiet sweep from a dead link.
    if (first || changed || std::chrono::steady_clock::now() - last_event >= kWatchKeepalive) {
      for (const v1::WatchEvent& event : events)
        if (!writer->Write(event)) return grpc::Status::CANCELLED;
      last_event = std::chrono::steady_clock::now();
    }
    if (all_finished) return grpc::Status::OK;
    for (int tick = 0; tick < 10; ++tick) {
      if (context->IsCancelled()) return grpc::Status::CANCELLED;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
}

}  // namespace pipeflow::server
