#pragma once
// Who may call what: with tokens configured, every call carries "authorization: Bearer TOKEN". The
// client token opens both services; the worker token opens the Worker service only (a worker cannot
// submit or cancel). Without tokens (loopback only) every call is let in.
#include <grpcpp/server_context.h>

#include <optional>
#include <string>

namespace pipeflow::server {

enum class ServiceName { pipeflow, worker };

class AccessControl {
 public:
  AccessControl() = default;  // open
  AccessControl(std::string client_token, std::optional<std::string> worker_token);

  grpc::Status check(const grpc::ServerContext& context, ServiceName service) const;

 private:
  std::optional<std::string> client_token_;
  std::optional<std::string> worker_token_;
};

}  // namespace pipeflow::server

// The first line of every RPC handler: returns the refusal unless the caller may use `service`.
#define PIPEFLOW_RETURN_IF_DENIED(access, context, service)                                         \
  do {                                                                                              \
    if (auto access_status_ = (access).check(*(context), (service)); !access_status_.ok()) return access_status_; \
  } while (false)
