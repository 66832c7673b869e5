#include "access.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <charconv>
#include <memory>

#include "rpc_status.h"

namespace pipeflow::server {
namespace {

using AddressList = std::unique_ptr<addrinfo, decltype(&freeaddrinfo)>;

// The addresses of HOST:PORT or [IPV6]:PORT to listen on; empty when the name does not resolve.
AddressList resolve(const std::string& listen) {
  const auto [host, port] = split_listen_address(listen);
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.empty() ? nullptr : host.c_str(), port.c_str(), &hints, &found) != 0) found = nullptr;
  return AddressList(found, &freeaddrinfo);
}

bool is_loopback(const sockaddr* address) {
  if (address->sa_family == AF_INET)
    return (ntohl(reinterpret_cast<const sockaddr_in*>(address)->sin_addr.s_addr) >> 24) == 127;
  return address->sa_family == AF_INET6 && IN6_IS_ADDR_LOOPBACK(&reinterpret_cast<const sockaddr_in6*>(address)->sin6_addr);
}

// Compares without stopping at the first difference, so that timing does not reveal the token.
bool same_secret(std::string_view given, const std::string& expected) {
  if (given.size() != expected.size()) return false;
  unsigned char difference = 0;
  for (std::size_t i = 0; i < given.size(); ++i) difference |= static_cast<unsigned char>(given[i] ^ expected[i]);
  return difference == 0;
}

}  // namespace

HostAndPort split_listen_address(const std::string& listen) {
  const auto colon = listen.rfind(':');
  std::string host = listen.substr(0, colon), port = colon == std::string::npos ? "" : listen.substr(colon + 1);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  return {host, port};
}

std::string with_bound_port(const std::string& listen, int port) {
  return listen.substr(0, listen.rfind(':')) + ":" + std::to_string(port);
}

std::optional<int> port_number(const HostAndPort& address) {
  const std::string& text = address.port;
  int port = -1;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), port);
  if (error != std::errc() || end != text.data() + text.size() || port < 0 || port > 65535) return std::nullopt;
  return port;
}

bool is_literal_loopback(const std::string& host) {
  if (host == "localhost") return true;
  addrinfo hints{};
  hints.ai_flags = AI_NUMERICHOST;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &found) != 0) return false;
  const AddressList addresses(found, &freeaddrinfo);
  return is_loopback(addresses->ai_addr);
}

bool is_loopback(const std::string& listen) {
  if (listen.starts_with("unix:")) return true;
  const AddressList addresses = resolve(listen);
  if (!addresses) return false;
  for (const addrinfo* a = addresses.get(); a != nullptr; a = a->ai_next)
    if (!is_loopback(a->ai_addr)) return false;
  return true;
}

std::error_code bind_error(const std::string& listen) {
  if (listen.starts_with("unix:")) return {};
  const AddressList addresses = resolve(listen);
  if (!addresses) return std::make_error_code(std::errc::address_not_available);
  for (const addrinfo* a = addresses.get(); a != nullptr; a = a->ai_next) {
    const int probe = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (probe < 0) continue;
    const int error = ::bind(probe, a->ai_addr, a->ai_addrlen) == 0 ? 0 : errno;
    ::close(probe);
    if (error != 0) return {error, std::system_category()};
  }
  return {};
}

AccessControl::AccessControl(std::string client_token, std::optional<std::string> worker_token)
    : client_token_(std::move(client_token)), worker_token_(std::move(worker_token)) {}

grpc::Status AccessControl::check(const grpc::ServerContext& context, ServiceName service) const {
  const auto& metadata = context.client_metadata();
  const auto header = metadata.find("authorization");
  if (header == metadata.end()) return check(std::nullopt, service);
  return check(std::string_view(header->second.data(), header->second.size()), service);
}

grpc::Status AccessControl::check(std::optional<std::string_view> authorization, ServiceName service) const {
  if (!client_token_) return grpc::Status::OK;
  constexpr std::string_view kBearer = "Bearer ";
  if (!authorization || !authorization->starts_with(kBearer))
    return unauthenticated("this server needs a token: authorization: Bearer TOKEN");
  const std::string_view token = authorization->substr(kBearer.size());
  if (same_secret(token, *client_token_)) return grpc::Status::OK;
  if (worker_token_ && same_secret(token, *worker_token_)) {
    if (service == ServiceName::worker) return grpc::Status::OK;
    return permission_denied("a worker's token cannot use the Pipeflow service");
  }
  return unauthenticated("wrong token");
}

}  // namespace pipeflow::server
