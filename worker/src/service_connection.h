#pragma once
// The worker's connection to pipeflow-server: one channel (TLS when a CA file is given), the Worker
// stub, and call contexts that carry the token and a deadline.
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <string>

#include "pipeflow/v1/service.grpc.pb.h"

namespace pipeflow::worker {

struct ConnectionOptions {
  std::string address;      // host:port
  std::string tls_ca_file;  // PEM roots to verify the server; empty: plaintext (loopback)
  std::string token_file;   // shared secret sent as "authorization: Bearer TOKEN"; empty: none
};

class ServiceConnection {
 public:
  // Throws InputFileError (common/text_file.h) when a file cannot be read, or the token file is open to others.
  explicit ServiceConnection(const ConnectionOptions& options);

  v1::Worker::Stub& worker() { return *worker_; }
  std::unique_ptr<grpc::ClientContext> context(std::chrono::milliseconds timeout) const;
  const std::string& address() const { return address_; }

 private:
  std::string address_;
  std::string token_;
  std::unique_ptr<v1::Worker::Stub> worker_;
};

// Errors worth trying again: the server is away or busy, not refusing.
bool is_transient(const grpc::Status& status);

}  // namespace pipeflow::worker
