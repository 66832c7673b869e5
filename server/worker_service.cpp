#include "worker_service.h"

#include <google/protobuf/util/time_util.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>

#include "job_messages.h"
#include "request_checks.h"
#include "result_file.h"
#include "rpc_status.h"
#include "scene/scene_file.h"

namespace pipeflow::server {
namespace {

constexpr auto kLongestClaimWait = std::chrono::seconds(30);

std::string short_token(const std::string& token) { return token.substr(0, 16); }

// Why a worker of worker_code, for which no job is unfinished, gets nothing: what the queue waits for.
std::string nothing_waits_for(const std::string& worker_code, const std::string& server_code,
                              const std::vector<CodeBacklog>& backlog) {
  std::string waiting;
  for (const CodeBacklog& code : backlog) {
    if (code.queued == 0) continue;
    waiting += (waiting.empty() ? "" : ", ") + queued_jobs_text(code) +
               (code.code_version == server_code ? " (this server's)" : "");
  }
  return "the worker runs code " + worker_code + " and no job waits for it: " +
         (waiting.empty() ? "no job is queued" : waiting) + "; this server queues new jobs for code " + server_code +
         " (pipeflow-worker --version tells a worker's code)";
}

// OK for a worker that may claim: one of the server's code, or of another code whose jobs are still
// queued or running (an old worker drains the old jobs). Else FAILED_PRECONDITION, since such a worker
// would wait for nothing.
grpc::Status check_code(Coordinator& coordinator, const v1::ClaimRequest& request) {
  const std::string& server_code = coordinator.options().code_version;
  if (request.code_version() == server_code) return grpc::Status::OK;
  auto backlog = coordinator.with_store([](JobStore& store, Timestamp) { return store.backlog_by_code(); });
  if (!backlog.ok()) return to_grpc(backlog.status(), request.worker_id());
  const auto of_worker = [&](const CodeBacklog& code) { return code.code_version == request.code_version(); };
  if (std::any_of(backlog->begin(), backlog->end(), of_worker)) return grpc::Status::OK;
  return failed_precondition("CODE_VERSION", request.worker_id(),
                             nothing_waits_for(request.code_version(), server_code, *backlog));
}

// The attempt an upload is for, named by the header its first message must be.
struct UploadAttempt {
  JobId job;
  std::string job_id, token;
  bool committed = false;  // it has committed its result already
};

template <class Message>
std::variant<UploadAttempt, grpc::Status> open_upload(grpc::ServerReader<Message>& reader, Coordinator& coordinator) {
  Message message;
  if (!reader.Read(&message) || !message.has_header()) return invalid_argument("header", "must come first");
  const v1::UploadHeader& header = message.header();
  const auto id = check_request(header);
  if (const auto* error = std::get_if<grpc::Status>(&id)) return *error;
  UploadAttempt attempt{std::get<JobId>(id), header.job_id(), header.attempt_token()};
  auto committed = coordinator.with_store(
      [&](JobStore& store, Timestamp) { return store.attempt_committed(attempt.job, attempt.token); });
  if (!committed.ok()) return to_grpc(committed.status(), attempt.job_id);
  attempt.committed = *committed;
  return attempt;
}

}  // namespace

grpc::Status WorkerService::file_limit(const std::string& field, const IncomingFile& file, std::size_t more) const {
  const std::uint64_t limit = coordinator_.options().max_result_bytes;
  if (file.size() + more <= limit) return grpc::Status::OK;
  return resource_exhausted(field, "the file would be over " + std::to_string(limit) +
                                       " bytes, the server's limit (pipeflow-server --max-result-size)");
}

grpc::Status WorkerService::Claim(grpc::ServerContext* context, const v1::ClaimRequest* request,
                                  v1::ClaimResponse* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::worker);
  if (grpc::Status refused = check_request(*request); !refused.ok()) return refused;
  if (grpc::Status refused = check_code(coordinator_, *request); !refused.ok()) return refused;
  const CoordinatorOptions& options = coordinator_.options();
  // Answer half a second before the caller's deadline, so that the answer arrives in time.
  const auto until = std::chrono::steady_clock::now() +
                     std::min<std::chrono::system_clock::duration>(
                         context->deadline() - std::chrono::system_clock::now() - std::chrono::milliseconds(500),
                         kLongestClaimWait);
  for (;;) {
    auto claimed = coordinator_.claim(request->worker_id(), request->code_version(), until,
                                      [context] { return context->IsCancelled(); });
    if (!claimed.ok()) return to_grpc(claimed.status(), request->worker_id());
    if (!claimed->has_value() || context->IsCancelled()) return grpc::Status::OK;
    const ::pipeflow::server::Claim& claim = **claimed;
    const std::string job = to_string(claim.job.id);
    try {
      // Resolved and validated at submission; the worker runs the resolved scene as it is.
      v1::Assignment& assignment = *response->mutable_assignment();
      *assignment.mutable_scene() = scene::parse_scene(claim.job.scene_text, job, false);
      *assignment.mutable_resolved_scene() = scene::parse_scene(claim.job.resolved_text, job, false);
    } catch (const std::exception& e) {
      // A stored scene that no longer parses: the job fails, not the worker.
      v1::Failure failure;
      failure.set_kind(v1::BAD_SCENE);
      failure.set_message(std::string("the stored scene no longer loads: ") + e.what());
      (void)coordinator_.with_store([&](JobStore& store, Timestamp now) {
        return store.fail(claim.job.id, claim.token, to_json(failure), Failure::permanent, now);
      });
      continue;
    }
    v1::Assignment& assignment = *response->mutable_assignment();
    assignment.set_job_id(job);
    assignment.set_attempt_token(claim.token);
    if (claim.job.checkpoint_path) {
      std::error_code missing;
      const auto size = std::filesystem::file_size(coordinator_.options().data_dir / *claim.job.checkpoint_path, missing);
      if (!missing) {
        assignment.set_checkpoint_size(size);
        assignment.set_checkpoint_step(static_cast<std::uint64_t>(claim.job.checkpoint_step.value_or(0)));
      }
    }
    const double lease = static_cast<double>(options.lease.count());
    assignment.set_lease_duration(lease);
    assignment.set_heartbeat_interval(lease / 4);
    spdlog::info("{} to {}{}", job, request->worker_id(),
                 assignment.checkpoint_size() > 0
                     ? " from its checkpoint at step " + std::to_string(assignment.checkpoint_step())
                     : std::string());
    return grpc::Status::OK;
  }
}

grpc::Status WorkerService::Heartbeat(grpc::ServerContext* context, const v1::HeartbeatRequest* request,
                                      v1::HeartbeatResponse* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::worker);
  const auto id = check_request(*request);
  if (const auto* error = std::get_if<grpc::Status>(&id)) return *error;
  const JobId job = std::get<JobId>(id);
  auto reply = coordinator_.with_store(
      [&](JobStore& store, Timestamp now) { return store.heartbeat(job, request->attempt_token(), now); });
  if (!reply.ok()) return to_grpc(reply.status(), request->job_id());
  if (!reply->cancelled && request->has_progress()) coordinator_.live().set_progress(job, request->progress());
  response->set_cancel(reply->cancelled);
  *response->mutable_lease_expires() = google::protobuf::util::TimeUtil::MillisecondsToTimestamp(
      reply->lease_expires_at.time_since_epoch().count());
  return grpc::Status::OK;
}

grpc::Status WorkerService::Upload(grpc::ServerContext* context, grpc::ServerReader<v1::UploadRequest>* reader,
                                   v1::UploadResponse* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::worker);
  auto opened = open_upload(*reader, coordinator_);
  if (const auto* error = std::get_if<grpc::Status>(&opened)) return *error;
  const UploadAttempt& attempt = std::get<UploadAttempt>(opened);
  const JobId job = attempt.job;
  const std::string& token = attempt.token;
  // A replay of a committed attempt is answered as committed and stores nothing.
  const bool replay = attempt.committed;
  v1::UploadRequest message;

  // Distinct names for every call, so that two calls for one attempt never write or remove each other's file.
  static std::atomic<std::uint64_t> uploads{0};
  const std::string name = attempt.job_id + "-" + short_token(token) + "-" + std::to_string(uploads++) + ".h5";
  std::optional<IncomingFile> file;
  while (reader->Read(&message)) {
    switch (message.part_case()) {
      case v1::UploadRequest::kProgress:
        if (!replay) coordinator_.live().set_progress(job, message.progress());
        break;
      case v1::UploadRequest::kFieldRow:
        if (!replay) response->set_rows_stored(coordinator_.live().add_row(job, message.field_row()));
        break;
      case v1::UploadRequest::kResultChunk: {
        if (replay) break;
        if (auto refused = check_chunk(message.result_chunk(), "result_chunk"); !refused.ok()) return refused;
        if (!file) file.emplace(coordinator_.results_dir() / name);
        if (auto refused = file_limit("result_chunk", *file, message.result_chunk().data().size()); !refused.ok())
          return refused;
        if (auto status = file->append(message.result_chunk().offset(), message.result_chunk().data()); !status.ok())
          return to_grpc(status, attempt.job_id);
        break;
      }
      case v1::UploadRequest::kEnd: {
        response->set_committed(replay);
        if (replay) return grpc::Status::OK;
        const v1::UploadEnd& end = message.end();
        if (auto refused = check_request(end); !refused.ok()) return refused;
        std::string result_path;
        if (end.result_size() > 0 || file) {
          if (!file) return invalid_argument("end.result_size", "is " + std::to_string(end.result_size()) +
                                                                    " but no result_chunk came");
          if (auto status = file->commit(end.result_size(), end.result_digest()); !status.ok())
            return to_grpc(status, attempt.job_id);
          result_path = "results/" + name;
        }
        const auto stored = coordinator_.with_store([&](JobStore& store, Timestamp now) -> Result<Job> {
          if (end.has_summary()) return store.complete(job, token, result_path, to_json(end.summary()), now);
          const Failure failure = end.failure().kind() == v1::WORKER_ERROR ? Failure::retryable : Failure::permanent;
          return store.fail(job, token, to_json(end.failure()), failure, now, result_path);
        });
        if (!stored.ok() || stored->result_path != result_path) {
          if (file) file->remove_committed();  // refused, or an identical upload committed first
        }
        if (!stored.ok()) return to_grpc(stored.status(), "end");
        if (is_finished(stored->state)) coordinator_.live().finish(job);
        if (stored->state == JobState::queued) coordinator_.job_queued();
        response->set_committed(stored->state == JobState::succeeded);
        spdlog::info("{} {}", attempt.job_id, to_string(stored->state));
        return grpc::Status::OK;
      }
      default:
        return invalid_argument("part", "a header may come only first");
    }
    if (context->IsCancelled()) return grpc::Status::CANCELLED;
  }
  return grpc::Status::OK;
}

grpc::Status WorkerService::UploadCheckpoint(grpc::ServerContext* context,
                                             grpc::ServerReader<v1::CheckpointUpload>* reader,
                                             v1::CheckpointReceipt* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::worker);
  auto opened = open_upload(*reader, coordinator_);
  if (const auto* error = std::get_if<grpc::Status>(&opened)) return *error;
  const UploadAttempt& attempt = std::get<UploadAttempt>(opened);
  const JobId job = attempt.job;
  const std::string& token = attempt.token;
  // Only a running attempt's checkpoint is worth receiving.
  if (attempt.committed)
    return failed_precondition("STATE", attempt.job_id, "the job has its result: no checkpoint is needed");
  v1::CheckpointUpload message;

  static std::atomic<std::uint64_t> uploads{0};
  const std::string name = "checkpoints/" + attempt.job_id + "-" + short_token(token) + "-" +
                           std::to_string(uploads++) + ".h5";
  IncomingFile file(coordinator_.options().data_dir / name);
  while (reader->Read(&message)) {
    if (context->IsCancelled()) return grpc::Status::CANCELLED;
    if (message.has_chunk()) {
      if (auto refused = check_chunk(message.chunk(), "chunk"); !refused.ok()) return refused;
      if (auto refused = file_limit("chunk", file, message.chunk().data().size()); !refused.ok()) return refused;
      if (auto status = file.append(message.chunk().offset(), message.chunk().data()); !status.ok())
        return to_grpc(status, attempt.job_id);
      continue;
    }
    if (!message.has_end()) return invalid_argument("part", "a header may come only first");
    const v1::CheckpointEnd& end = message.end();
    if (auto refused = check_request(end); !refused.ok()) return refused;
    if (auto status = file.commit(end.size(), end.digest()); !status.ok()) return to_grpc(status, attempt.job_id);
    const auto recorded = coordinator_.with_store([&](JobStore& store, Timestamp now) {
      return store.record_checkpoint(job, token, name, static_cast<std::int64_t>(end.step()), end.simulated_time(), now);
    });
    if (!recorded.ok()) {
      file.remove_committed();
      return to_grpc(recorded.status(), attempt.job_id);
    }
    std::error_code ignored;
    if (*recorded) std::filesystem::remove(coordinator_.options().data_dir / **recorded, ignored);
    response->set_step(end.step());
    return grpc::Status::OK;
  }
  return invalid_argument("end", "is missing: the checkpoint was not stored");
}

grpc::Status WorkerService::GetCheckpoint(grpc::ServerContext* context, const v1::GetCheckpointRequest* request,
                                          grpc::ServerWriter<v1::ResultChunk>* writer) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::worker);
  const auto id = check_request(*request);
  if (const auto* error = std::get_if<grpc::Status>(&id)) return *error;
  const JobId job = std::get<JobId>(id);
  auto found = coordinator_.with_store([&](JobStore& store, Timestamp) -> Result<Job> {
    PIPEFLOW_ASSIGN_OR_RETURN(const bool committed, store.attempt_committed(job, request->attempt_token()));
    if (committed) return Status(StatusCode::failed_precondition, "the attempt has its result");
    return store.get(job);
  });
  if (!found.ok()) return to_grpc(found.status(), request->job_id());
  if (!found->checkpoint_path) return not_found("checkpoint", request->job_id(), "job " + request->job_id() + " has no checkpoint");
  const Status sent = send_file(coordinator_.options().data_dir / *found->checkpoint_path, *writer, *context);
  if (!sent.ok() && sent.code() != StatusCode::cancelled)
    return not_found("checkpoint", request->job_id(), sent.message());
  return to_grpc(sent, request->job_id());
}

grpc::Status WorkerService::Release(grpc::ServerContext* context, const v1::ReleaseRequest* request,
                                    v1::ReleaseResponse* response) {
  PIPEFLOW_RETURN_IF_DENIED(access_, context, ServiceName::worker);
  const auto id = check_request(*request);
  if (const auto* error = std::get_if<grpc::Status>(&id)) return *error;
  const JobId job = std::get<JobId>(id);
  const std::string& reason = request->reason();
  auto released = coordinator_.with_store([&](JobStore& store, Timestamp now) {
    return store.release(job, request->attempt_token(), reason.empty() ? "released by its worker" : reason, now);
  });
  if (!released.ok()) return to_grpc(released.status(), request->job_id());
  response->set_state(to_message(released->state));
  if (released->state == JobState::queued) {
    coordinator_.job_queued();
    spdlog::info("{} handed back ({}): queued", request->job_id(),
                 released->checkpoint_step ? "checkpoint at step " + std::to_string(*released->checkpoint_step)
                                           : std::string("no checkpoint"));
  }
  return grpc::Status::OK;
}

}  // namespace pipeflow::server
