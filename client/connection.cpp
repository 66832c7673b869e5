#include "connection.h"

#include <iomanip>
#include <random>
#include <sstream>

#include "common/text_file.h"
#include "common/token_file.h"

namespace pipeflow::client {

namespace {
std::string read_local_file(const std::string& path, const std::string& what) {
  std::optional<std::string> content;
  try {
    content = read_file(path);
  } catch (const InputFileError& e) {
    throw ClientError(ExitCode::bad_input, "the " + what + ": " + e.what());
  }
  if (!content) throw ClientError(ExitCode::bad_input, "cannot read the " + what + " " + path);
  return std::move(*content);
}

std::string trimmed(const std::string& text) { return std::string(trim(text)); }

std::shared_ptr<grpc::ChannelCredentials> credentials(const ClientOptions& options) {
  if (options.tls_ca.empty()) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = read_local_file(options.tls_ca, "CA certificate file (--tls-ca)");
  if (trimmed(ssl.pem_root_certs).empty())
    throw ClientError(ExitCode::bad_input, "the CA certificate file " + options.tls_ca + " is empty");
  return grpc::SslCredentials(ssl);
}

std::string authorization(const ClientOptions& options) {
  if (options.token_file.empty()) return {};
  try {
    return "Bearer " + read_token_file(options.token_file);
  } catch (const InputFileError& e) {
    throw ClientError(ExitCode::bad_input, e.what());
  }
}

grpc::ChannelArguments channel_arguments() {
  grpc::ChannelArguments arguments;
  // gRPC waits up to 2 minutes between tries to connect; a wait for a server that is starting (ping
  // --wait, watch reopening its stream) should notice it within a second.
  arguments.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 1000);
  return arguments;
}
}  // namespace

std::string new_request_id() {
  std::random_device random;
  std::ostringstream id;
  id << std::hex << std::setfill('0');
  for (int i = 0; i < 4; ++i) id << std::setw(8) << random();
  return id.str();
}

Connection::Connection(const ClientOptions& options)
    : stub_(v1::Pipeflow::NewStub(
          grpc::CreateCustomChannel(options.server, credentials(options), channel_arguments()))),
      authorization_(authorization(options)),
      timeout_(std::chrono::duration_cast<std::chrono::system_clock::duration>(
          std::chrono::duration<double>(options.timeout))) {}

void Connection::authorize(grpc::ClientContext& context) const {
  if (!authorization_.empty()) context.AddMetadata("authorization", authorization_);
}

}  // namespace pipeflow::client
