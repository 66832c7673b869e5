#include "pipeflow_service.h"

#include <google/protobuf/text_format.h>
#include <google/protobuf/util/time_util.h>
#include <spdlog/spdlog.h>

#include <array>
#include <fstream>
#include <map>
#include <optional>
#include <thread>
#include <variant>

#include "field_rows.h"
#include "fits.h"
#include "job_messages.h"
#include "request_checks.h"
#include "result_file.h"
#include "rpc_status.h"
#include "scene/scene_file.h"
#include "scene/scene_preparation.h"
#include "study.h"
#include "sweep.h"

namespace pipeflow::server {
namespace {

// The token of the page after `filter`'s, when that page came back full (a job or sweep listing).
template <class Filter>
std::string next_page_token(std::size_t listed, const Filter& filter) {
  return static_cast<std::int64_t>(listed) == filter.limit ? std::to_string(filter.offset + filter.limit) : "";
}

constexpr int kWatchEventJobs = 1000;
constexpr auto kWatchKeepalive = std::chrono::seconds(10);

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
  std::array<std::int64_t, kJobStateCount> in{};
  for (const Job& job : jobs) ++in[static_cast<int>(job.state)];
  return counts_message(in);
}

}  // namespace

v1::Job PipeflowService::message(const Job& job, bool with_scenes) const {
  const CoordinatorOptions& options = coordinator_.options();
  return to_message(job, coordinator_.live(),
                    {.with_scenes = with_scenes,
                     .data_dir = options.data_dir,
                     .max_attempts = options.store.max_attempts,
                     .max_lost_workers = options.store.max_lost_workers});
}

grpc::Status PipeflowService::Submit(grpc::ServerContext* context, const v1::SubmitRequest* request,
                                     v1::SubmitResponse* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::pipeflow);
  auto checked = check_request(*request);
  if (const auto* error = std::get_if<grpc::Status>(&checked)) return *error;
  const auto& [prepared, naming] = std::get<Submission<scene::PreparedScene>>(checked);
  const SceneToRun scene = scene_to_run(request->scene(), prepared.resolved, coordinator_.options().code_version);
  auto submitted = coordinator_.with_store([&](JobStore& store, Timestamp now) {
    return store.submit(scene, std::nullopt, request->force(), now, request->request_id(), naming);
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
  auto checked = check_request(*request);
  if (const auto* error = std::get_if<grpc::Status>(&checked)) return *error;
  const auto& [points, naming] = std::get<Submission<std::vector<SweepPoint>>>(checked);
  const std::string& code_version = coordinator_.options().code_version;
  std::vector<SceneToRun> scenes;
  scenes.reserve(points.size());
  for (const SweepPoint& point : points) {
    scenes.push_back(
        scene_to_run(point.scene, point.resolved, code_version, static_cast<std::int64_t>(point.index), point.values));
  }
  std::string spec_text;
  google::protobuf::TextFormat::PrintToString(request->sweep(), &spec_text);
  auto created = coordinator_.with_store([&](JobStore& store, Timestamp now) {
    return store.create_sweep(spec_text, scenes, request->force(), now, request->request_id(), naming);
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
  auto checked = check_request(*request);
  if (const auto* error = std::get_if<grpc::Status>(&checked)) return *error;
  const JobFilter& filter = std::get<JobFilter>(checked);
  auto jobs = coordinator_.with_store([&](JobStore& store, Timestamp) -> Result<std::vector<Job>> {
    if (filter.sweep) PIPEFLOW_RETURN_IF_ERROR(store.get(*filter.sweep));
    return store.list(filter);
  });
  if (!jobs.ok()) return to_grpc(jobs.status(), request->sweep_id());
  for (const Job& job : *jobs) *response->add_jobs() = message(job, false);
  response->set_next_page_token(next_page_token(jobs->size(), filter));
  return grpc::Status::OK;
}

grpc::Status PipeflowService::ListSweeps(grpc::ServerContext* context, const v1::ListSweepsRequest* request,
                                         v1::ListSweepsResponse* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::pipeflow);
  auto checked = check_request(*request);
  if (const auto* error = std::get_if<grpc::Status>(&checked)) return *error;
  const SweepFilter& filter = std::get<SweepFilter>(checked);
  auto sweeps = coordinator_.with_store([&](JobStore& store, Timestamp) { return store.list_sweeps(filter); });
  if (!sweeps.ok()) return to_grpc(sweeps.status(), "sweeps");
  for (const Sweep& sweep : *sweeps) *response->add_sweeps() = to_message(sweep);
  response->set_next_page_token(next_page_token(sweeps->size(), filter));
  return grpc::Status::OK;
}

grpc::Status PipeflowService::Delete(grpc::ServerContext* context, const v1::DeleteRequest* request,
                                     v1::DeleteResponse* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::pipeflow);
  const auto checked = check_request(*request);
  if (const auto* error = std::get_if<grpc::Status>(&checked)) return *error;
  const JobOrSweep& target = std::get<JobOrSweep>(checked);
  const std::filesystem::path& data_dir = coordinator_.options().data_dir;
  // The files go after the rows' commit, still under the store's lock: no upload names them meanwhile.
  auto removed = coordinator_.with_store([&](JobStore& store, Timestamp now) -> Result<std::uint64_t> {
    PIPEFLOW_ASSIGN_OR_RETURN(const Erased erased,
                              std::visit([&](auto id) { return store.erase(id, request->force(), now); }, target));
    for (const JobId job : erased.jobs) coordinator_.live().finish(job);
    std::uint64_t files = 0;
    for (const std::string& file : erased.files) {
      std::error_code error;
      if (std::filesystem::remove(data_dir / file, error)) ++files;
      if (error) spdlog::warn("{} is not removed: {}", file, error.message());
    }
    response->set_jobs(erased.jobs.size());
    return files;
  });
  if (!removed.ok()) return to_grpc(removed.status(), request->id());
  response->set_files(*removed);
  response->set_id(request->id());
  spdlog::info("{} deleted: {} job(s), {} file(s)", request->id(), response->jobs(), response->files());
  return grpc::Status::OK;
}

grpc::Status PipeflowService::GetJob(grpc::ServerContext* context, const v1::GetJobRequest* request,
                                     v1::Job* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::pipeflow);
  const auto id = check_request(*request);
  if (const auto* error = std::get_if<grpc::Status>(&id)) return *error;
  auto job = coordinator_.with_store([&](JobStore& store, Timestamp) { return store.get(std::get<JobId>(id)); });
  if (!job.ok()) return to_grpc(job.status(), request->job_id());
  *response = message(*job, true);
  return grpc::Status::OK;
}

grpc::Status PipeflowService::Cancel(grpc::ServerContext* context, const v1::CancelRequest* request,
                                     v1::CancelResponse* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::pipeflow);
  const auto checked = check_request(*request);
  if (const auto* error = std::get_if<grpc::Status>(&checked)) return *error;
  const JobOrSweep& target = std::get<JobOrSweep>(checked);
  auto cancelled = change_jobs(target, request->id(), JobState::cancelled, &JobStore::cancel, &JobStore::cancel);
  if (auto* error = std::get_if<grpc::Status>(&cancelled)) return *error;
  if (const auto* job = std::get_if<JobId>(&target)) coordinator_.live().finish(*job);
  response->set_cancelled(std::get<std::int64_t>(cancelled));
  return grpc::Status::OK;
}

grpc::Status PipeflowService::Retry(grpc::ServerContext* context, const v1::RetryRequest* request,
                                    v1::RetryResponse* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::pipeflow);
  const auto checked = check_request(*request);
  if (const auto* error = std::get_if<grpc::Status>(&checked)) return *error;
  auto requeued =
      change_jobs(std::get<JobOrSweep>(checked), request->id(), JobState::queued, &JobStore::retry, &JobStore::retry);
  if (auto* error = std::get_if<grpc::Status>(&requeued)) return *error;
  coordinator_.job_queued();
  response->set_requeued(std::get<std::int64_t>(requeued));
  return grpc::Status::OK;
}

std::variant<std::int64_t, grpc::Status> PipeflowService::change_jobs(const JobOrSweep& target, const std::string& id,
                                                                      JobState entered, JobChange job_change,
                                                                      SweepChange sweep_change) {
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
  const auto id = check_request(*request);
  if (const auto* error = std::get_if<grpc::Status>(&id)) return *error;
  auto job = coordinator_.with_store([&](JobStore& store, Timestamp) { return store.get(std::get<JobId>(id)); });
  if (!job.ok()) return to_grpc(job.status(), request->job_id());
  if (!job->result_path) {
    return failed_precondition("STATE", request->job_id(),
                               "job " + request->job_id() + " is " + std::string(to_string(job->state)) +
                                   " and has no result file");
  }
  const Status sent = send_file(coordinator_.options().data_dir / *job->result_path, *writer, *context);
  if (!sent.ok() && sent.code() != StatusCode::cancelled)
    return internal_error("the result file of " + request->job_id() + ": " + sent.message());
  return to_grpc(sent, request->job_id());
}

grpc::Status PipeflowService::GetStudy(grpc::ServerContext* context, const v1::GetStudyRequest* request,
                                       v1::Study* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::pipeflow);
  const auto id = check_request(*request);
  if (const auto* error = std::get_if<grpc::Status>(&id)) return *error;
  const SweepId sweep = std::get<SweepId>(id);
  auto found = coordinator_.with_store([&](JobStore& store, Timestamp) { return store.get(sweep); });
  if (!found.ok()) return to_grpc(found.status(), request->sweep_id());
  auto jobs = sweep_jobs(coordinator_, sweep);
  if (!jobs.ok()) return to_grpc(jobs.status(), request->sweep_id());
  try {
    *response = build_study(*jobs, *request, coordinator_.options().data_dir);
  } catch (const fits::FitError& e) {
    return failed_precondition("FIT", request->sweep_id(), std::string(v1::StudyFit_Name(request->fit())) + ": " + e.what());
  } catch (const StoredDataError& e) {
    return internal_error(e.what());
  }
  return grpc::Status::OK;
}

grpc::Status PipeflowService::Watch(grpc::ServerContext* context, const v1::WatchRequest* request,
                                    grpc::ServerWriter<v1::WatchEvent>* writer) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::pipeflow);
  const auto parsed = check_request(*request);
  if (const auto* error = std::get_if<grpc::Status>(&parsed)) return *error;
  const JobOrSweep id = std::get<JobOrSweep>(parsed);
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
    const bool changed = events.size() > 1 || events[0].jobs_size() > 0;
    if (first || changed) {
      for (const v1::WatchEvent& event : events)
        if (!writer->Write(event)) return grpc::Status::CANCELLED;
      last_event = std::chrono::steady_clock::now();
    }
    if (request->field_rows()) {
      RowEvents rows([writer](const v1::WatchEvent& event) { return writer->Write(event); }, events[0].time());
      const CoordinatorOptions& options = coordinator_.options();
      if (!send_field_rows(jobs->front(), coordinator_.live(), options.data_dir, rows_sent, rows) || !rows.flush())
        return grpc::Status::CANCELLED;
      if (rows.wrote()) last_event = std::chrono::steady_clock::now();
    }
    // An event at least every kWatchKeepalive, so that a watcher can tell a quiet sweep from a dead link.
    if (std::chrono::steady_clock::now() - last_event >= kWatchKeepalive) {
      if (!writer->Write(events[0])) return grpc::Status::CANCELLED;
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
