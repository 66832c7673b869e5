#pragma once
// Who may call what: with tokens configured, every call carries "authorization: Bearer TOKEN". The
// client token opens both services; the worker token opens the Worker service only (a worker cannot
// submit or cancel). Without tokens (loopback only) every call is let in.
#include <grpcpp/server_context.h>

#include <optional>
#include <string>
#include <string_view>
#include <system_error>

namespace pipeflow::server {

enum class ServiceName { pipeflow, worker };

// Whether every address `listen` (HOST:PORT, [IPV6]:PORT or unix:PATH) resolves to is this machine's
// loopback (127.0.0.0/8, ::1): only those are served without TLS and a token. A name that does not
// resolve is not loopback.
bool is_loopback(const std::string& listen);
// Whether `host` is a loopback address written out (127.0.0.0/8, ::1) or "localhost": loopback without
// asking DNS, which a DNS-rebinding name (one that resolves to 127.0.0.1 for a while) would pass.
bool is_literal_loopback(const std::string& host);
// HOST:PORT or [IPV6]:PORT split into the host (without brackets) and the port; no colon: all host.
struct HostAndPort {
  std::string host, port;
};
HostAndPort split_listen_address(const std::string& listen);
// `listen` (HOST:PORT) with the port that was bound in place of its own (0 picks one).
std::string with_bound_port(const std::string& listen, int port);
// The port as a number, when it is one from 0 to 65535.
std::optional<int> port_number(const HostAndPort& address);
// Why `listen` cannot be bound: the system's error for the first of its addresses that fails to bind
// (std::errc::address_in_use for a busy port, address_not_available for a name that does not resolve),
// or none when each binds.
std::error_code bind_error(const std::string& listen);

class AccessControl {
 public:
  AccessControl() = default;  // open
  AccessControl(std::string client_token, std::optional<std::string> worker_token);

  grpc::Status check(const grpc::ServerContext& context, ServiceName service) const;
  // The same check of an "authorization" header's value as any transport carries it (the HTTP status
  // page's requests too); none when the caller sent none.
  grpc::Status check(std::optional<std::string_view> authorization, ServiceName service) const;
  bool open() const { return !client_token_; }  // every call is let in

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
