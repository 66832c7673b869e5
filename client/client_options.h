#pragma once
// The global options, shared by every subcommand.
#include <string>

namespace pipeflow::client {

struct ClientOptions {
  std::string server;      // host:port
  std::string tls_ca;      // PEM root certificates; empty: a plaintext channel
  std::string token_file;  // shared secret sent as "authorization: Bearer TOKEN"; empty: none
  double timeout = 30;     // s, the deadline of unary calls
};

}  // namespace pipeflow::client
