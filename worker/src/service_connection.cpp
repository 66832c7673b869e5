#include "service_connection.h"

#include "common/text_file.h"
#include "common/token_file.h"

namespace pipeflow::worker {

ServiceConnection::ServiceConnection(const ConnectionOptions& options) : address_(options.address) {
  if (!options.token_file.empty()) token_ = read_token_file(options.token_file);
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (!options.tls_ca_file.empty()) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = read_required_file(options.tls_ca_file);
    credentials = grpc::SslCredentials(ssl);
  }
  grpc::ChannelArguments arguments;
  // Reconnect within a few seconds of the server coming back, not gRPC's default of up to two minutes.
  arguments.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 5000);
  worker_ = v1::Worker::NewStub(grpc::CreateCustomChannel(options.address, credentials, arguments));
}

std::unique_ptr<grpc::ClientContext> ServiceConnection::context(std::chrono::milliseconds timeout) const {
  auto context = std::make_unique<grpc::ClientContext>();
  context->set_deadline(std::chrono::system_clock::now() + timeout);
  if (!token_.empty()) context->AddMetadata("authorization", "Bearer " + token_);
  return context;
}

bool is_transient(const grpc::Status& status) {
  switch (status.error_code()) {
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::DEADLINE_EXCEEDED:
    case grpc::StatusCode::INTERNAL:
    case grpc::StatusCode::UNKNOWN:
    case grpc::StatusCode::CANCELLED:
      return true;
    // The server's cap on the calls it serves at once (it has no details, unlike a refused size).
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return status.error_details().empty();
    default:
      return false;
  }
}

}  // namespace pipeflow::worker
