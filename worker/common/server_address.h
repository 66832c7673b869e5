#pragma once
// The address of pipeflow-server as the programs take it (pipeflow --server, pipeflow-worker serve
// --server, PIPEFLOW_SERVER, pipeflow-server --listen): HOST:PORT, [IPV6]:PORT or unix:PATH, a HOST alone
// meaning the default port. gRPC would take "127.0.0.1" as port 0 and "http://..." as a name to resolve.
#include <stdexcept>
#include <string>

namespace pipeflow {

// The port pipeflow-server listens on unless told otherwise.
inline constexpr int kDefaultServerPort = 50051;
inline const std::string kDefaultServerAddress = "127.0.0.1:" + std::to_string(kDefaultServerPort);

class ServerAddressError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

enum class PortZero { refused, allowed };  // allowed to listen on: a free port is picked

// The address with a port: `given` as it is, or with ":50051" added to a host alone. Throws
// ServerAddressError, saying what to write instead, for a scheme (http://...), an IPv6 address without
// brackets, an empty host, a port that is not a number in [1, 65535] (or 0, when allowed).
std::string address_with_port(const std::string& given, PortZero port_zero = PortZero::refused);

}  // namespace pipeflow
