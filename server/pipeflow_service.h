#pragma once
// The client's service (pipeflow.v1.Pipeflow): submitting, listing, cancelling, retrying, deleting, downloading,
// studies and watching. Every call checks its token and its input before it touches the store.
#include <variant>

#include "access.h"
#include "coordinator.h"
#include "pipeflow/v1/service.grpc.pb.h"
#include "request_checks.h"

namespace pipeflow::server {

class PipeflowService final : public v1::Pipeflow::Service {
 public:
  PipeflowService(Coordinator& coordinator, const AccessControl& access) : coordinator_(coordinator), access_(access) {}

  grpc::Status Submit(grpc::ServerContext* context, const v1::SubmitRequest* request,
                      v1::SubmitResponse* response) override;
  grpc::Status SubmitSweep(grpc::ServerContext* context, const v1::SubmitSweepRequest* request,
                           v1::SubmitSweepResponse* response) override;
  grpc::Status ListJobs(grpc::ServerContext* context, const v1::ListJobsRequest* request,
                        v1::ListJobsResponse* response) override;
  grpc::Status ListSweeps(grpc::ServerContext* context, const v1::ListSweepsRequest* request,
                          v1::ListSweepsResponse* response) override;
  grpc::Status Delete(grpc::ServerContext* context, const v1::DeleteRequest* request,
                      v1::DeleteResponse* response) override;
  grpc::Status GetJob(grpc::ServerContext* context, const v1::GetJobRequest* request, v1::Job* response) override;
  grpc::Status Cancel(grpc::ServerContext* context, const v1::CancelRequest* request,
                      v1::CancelResponse* response) override;
  grpc::Status Retry(grpc::ServerContext* context, const v1::RetryRequest* request,
                     v1::RetryResponse* response) override;
  grpc::Status GetResult(grpc::ServerContext* context, const v1::GetResultRequest* request,
                         grpc::ServerWriter<v1::ResultChunk>* writer) override;
  grpc::Status GetStudy(grpc::ServerContext* context, const v1::GetStudyRequest* request,
                        v1::Study* response) override;
  grpc::Status Watch(grpc::ServerContext* context, const v1::WatchRequest* request,
                     grpc::ServerWriter<v1::WatchEvent>* writer) override;

 private:
  v1::Job message(const Job& job, bool with_scenes) const;
  // Cancel and Retry: one job, or each job of a sweep (`id` as the request named it); counted by how many
  // entered the state.
  using JobChange = Result<Job> (JobStore::*)(JobId, Timestamp);
  using SweepChange = Result<Sweep> (JobStore::*)(SweepId, Timestamp);
  std::variant<std::int64_t, grpc::Status> change_jobs(const JobOrSweep& target, const std::string& id,
                                                       JobState entered, JobChange job_change, SweepChange sweep_change);

  Coordinator& coordinator_;
  const AccessControl& access_;
};

}  // namespace pipeflow::server
