#include "access.h"

#include "rpc_status.h"

namespace pipeflow::server {
namespace {

// Compares without stopping at the first difference, so that timing does not reveal the token.
bool same_secret(std::string_view given, const std::string& expected) {
  if (given.size() != expected.size()) return false;
  unsigned char difference = 0;
  for (std::size_t i = 0; i < given.size(); ++i) difference |= static_cast<unsigned char>(given[i] ^ expected[i]);
  return difference == 0;
}

}  // namespace

AccessControl::AccessControl(std::string client_token, std::optional<std::string> worker_token)
    : client_token_(std::move(client_token)), worker_token_(std::move(worker_token)) {}

grpc::Status AccessControl::check(const grpc::ServerContext& context, ServiceName service) const {
  if (!client_token_) return grpc::Status::OK;
  const auto& metadata = context.client_metadata();
  const auto header = metadata.find("authorization");
  constexpr std::string_view kBearer = "Bearer ";
  if (header == metadata.end() || !std::string_view(header->second.data(), header->second.size()).starts_with(kBearer))
    return unauthenticated("this server needs a token: authorization: Bearer TOKEN");
  const std::string_view token(header->second.data() + kBearer.size(), header->second.size() - kBearer.size());
  if (same_secret(token, *client_token_)) return grpc::Status::OK;
  if (worker_token_ && same_secret(token, *worker_token_)) {
    if (service == ServiceName::worker) return grpc::Status::OK;
    return permission_denied("a worker's token cannot use the Pipeflow service");
  }
  return unauthenticated("wrong token");
}

}  // namespace pipeflow::server
