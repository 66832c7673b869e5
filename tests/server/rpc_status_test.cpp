// The gRPC statuses the server answers with (server/rpc_status.h).
#include "rpc_status.h"

#include <gtest/gtest.h>

#include <regex>

#include "logging/logging.h"

namespace pipeflow::server {
namespace {

// An internal error reaches the caller as INTERNAL with an id, and its SQL and paths only the log.
TEST(RpcStatus, InternalErrorsGiveTheCallerAnIdAndTheLogTheirText) {
  const std::string detail = "UPDATE jobs SET state = 'queued' failed: disk I/O error (/data/pipeflow.db)";
  logging::setup_logging("pipeflow-server", "info");  // to stderr, as pipeflow-server's main sets it up
  ::testing::internal::CaptureStderr();
  const grpc::Status status = to_grpc(Status(StatusCode::internal, detail), "j1");
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INTERNAL);
  EXPECT_EQ(status.error_message().find("UPDATE"), std::string::npos) << status.error_message();
  EXPECT_EQ(status.error_message().find("pipeflow.db"), std::string::npos) << status.error_message();
  std::smatch id;
  const std::string message = status.error_message();
  ASSERT_TRUE(std::regex_search(message, id, std::regex("internal error (E[0-9a-f]{8})"))) << message;
  EXPECT_NE(log.find(" error pipeflow-server: internal error " + id[1].str() + ": " + detail), std::string::npos)
      << log;
  // Each error its own id.
  ::testing::internal::CaptureStderr();
  const grpc::Status second = internal_error(detail);
  ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(second.error_message().find(id[1].str()), std::string::npos);
}

}  // namespace
}  // namespace pipeflow::server
