#pragma once
// The two ways a command fails; main turns each into a message on stderr and an exit code.
#include <grpcpp/support/status.h>

#include <stdexcept>
#include <string>
#include <utility>

#include "exit_codes.h"

namespace pipeflow::client {

// A failure on this side: a local file, an answer that does not add up, unfinished jobs.
class ClientError : public std::runtime_error {
 public:
  ClientError(ExitCode exit_code, const std::string& message)
      : std::runtime_error(message), exit_code_(exit_code) {}
  ExitCode exit_code() const { return exit_code_; }

 private:
  ExitCode exit_code_;
};

// A call the server (or the channel) answered with an error; the status keeps its details.
class RpcError : public std::runtime_error {
 public:
  explicit RpcError(grpc::Status status)
      : std::runtime_error(status.error_message()), status_(std::move(status)) {}
  const grpc::Status& status() const { return status_; }

 private:
  grpc::Status status_;
};

inline void throw_if_error(const grpc::Status& status) {
  if (!status.ok()) throw RpcError(status);
}

}  // namespace pipeflow::client
