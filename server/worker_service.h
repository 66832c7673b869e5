#pragma once
// The workers' service (pipeflow.v1.Worker): claiming jobs, heartbeats, the upload of what a run
// measures and of its result file, committed exactly once, and of its checkpoints, which the job's next
// attempt fetches; a stopping worker hands its job back.
#include "access.h"
#include "coordinator.h"
#include "result_file.h"
#include "pipeflow/v1/service.grpc.pb.h"

namespace pipeflow::server {

class WorkerService final : public v1::Worker::Service {
 public:
  WorkerService(Coordinator& coordinator, const AccessControl& access) : coordinator_(coordinator), access_(access) {}

  grpc::Status Claim(grpc::ServerContext* context, const v1::ClaimRequest* request,
                     v1::ClaimResponse* response) override;
  grpc::Status Heartbeat(grpc::ServerContext* context, const v1::HeartbeatRequest* request,
                         v1::HeartbeatResponse* response) override;
  grpc::Status Upload(grpc::ServerContext* context, grpc::ServerReader<v1::UploadRequest>* reader,
                      v1::UploadResponse* response) override;
  grpc::Status UploadCheckpoint(grpc::ServerContext* context, grpc::ServerReader<v1::CheckpointUpload>* reader,
                                v1::CheckpointReceipt* response) override;
  grpc::Status GetCheckpoint(grpc::ServerContext* context, const v1::GetCheckpointRequest* request,
                             grpc::ServerWriter<v1::ResultChunk>* writer) override;
  grpc::Status Release(grpc::ServerContext* context, const v1::ReleaseRequest* request,
                       v1::ReleaseResponse* response) override;

 private:
  // OK, or RESOURCE_EXHAUSTED naming `field` when `more` bytes would take `file` over the server's limit.
  grpc::Status file_limit(const std::string& field, const IncomingFile& file, std::size_t more) const;

  Coordinator& coordinator_;
  const AccessControl& access_;
};

}  // namespace pipeflow::server
