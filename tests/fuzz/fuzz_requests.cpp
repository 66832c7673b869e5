// libFuzzer target: each call's request check (server/request_checks.h) on whatever message the bytes
// parse into. The first byte picks the message, the rest is its wire format, as gRPC would hand it over.
//
// A check accepts or refuses. A refusal must be INVALID_ARGUMENT or RESOURCE_EXHAUSTED, and it must fit
// the 8 KiB of metadata a gRPC client accepts, or the user sees "metadata size exceeds limit" instead of
// it. Anything else (another code, an exception, a crash, a sanitizer report) is a bug.
//
// The corpus, corpus/requests/, is one request of each kind, written by protoc from text format, e.g.
//   { printf '\x03'; echo 'job_id: "j42"' | protoc -I proto --encode=pipeflow.v1.GetJobRequest \
//       proto/pipeflow/v1/service.proto; } > tests/fuzz/corpus/requests/get-job
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <type_traits>
#include <variant>

#include <google/protobuf/stubs/logging.h>

#include "request_checks.h"

namespace {

using namespace pipeflow;

// What a status costs in a client's metadata: gRPC sends the message percent-encoded (each byte outside
// printable ASCII, and '%', as three) and the details base64-encoded, and counts 32 bytes more for each
// of the three entries beside their keys.
std::size_t metadata_bytes(const grpc::Status& status) {
  std::size_t message = 0;
  for (const unsigned char c : status.error_message()) message += (c < 0x20 || c > 0x7e || c == '%') ? 3 : 1;
  const std::size_t details = (status.error_details().size() + 2) / 3 * 4;
  const std::size_t keys = std::string("grpc-status").size() + std::string("grpc-message").size() +
                           std::string("grpc-status-details-bin").size();
  return 2 /* the code */ + message + details + keys + 3 * 32;
}

void expect_fair(const grpc::Status& status) {
  if (status.ok()) return;
  const auto code = status.error_code();
  if (code != grpc::StatusCode::INVALID_ARGUMENT && code != grpc::StatusCode::RESOURCE_EXHAUSTED) {
    std::fprintf(stderr, "refused with code %d: %s\n", static_cast<int>(code), status.error_message().c_str());
    std::abort();
  }
  if (metadata_bytes(status) > 8192) {
    std::fprintf(stderr, "a refusal of %zu bytes of metadata: %s\n", metadata_bytes(status),
                 status.error_message().c_str());
    std::abort();
  }
}

template <class T>
void expect_fair(const server::Checked<T>& checked) {
  if (const auto* refused = std::get_if<grpc::Status>(&checked)) expect_fair(*refused);
}

// The message of kind T parsed from the bytes, then checked; bytes that are no such message are skipped.
template <class Request>
void check_parsed(const std::uint8_t* data, std::size_t size) {
  Request request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return;
  if constexpr (std::is_same_v<Request, v1::SubmitSweepRequest>)
    expect_fair(server::check_request(request, 64));  // a few points, so that an input runs in milliseconds
  else
    expect_fair(server::check_request(request));
}

void check_upload(const std::uint8_t* data, std::size_t size) {
  v1::UploadRequest message;
  if (!message.ParseFromArray(data, static_cast<int>(size))) return;
  if (message.has_header()) expect_fair(server::check_request(message.header()));
  if (message.has_end()) expect_fair(server::check_request(message.end()));
  if (message.has_result_chunk()) expect_fair(server::check_chunk(message.result_chunk(), "result_chunk"));
}

void check_checkpoint_upload(const std::uint8_t* data, std::size_t size) {
  v1::CheckpointUpload message;
  if (!message.ParseFromArray(data, static_cast<int>(size))) return;
  if (message.has_header()) expect_fair(server::check_request(message.header()));
  if (message.has_end()) expect_fair(server::check_request(message.end()));
  if (message.has_chunk()) expect_fair(server::check_chunk(message.chunk(), "chunk"));
}

// In the order of service.proto's calls (those added later at the end, so that the corpus keeps its
// meaning): the first byte of an input, modulo their count, picks one.
const std::function<void(const std::uint8_t*, std::size_t)> kChecks[] = {
    check_parsed<v1::SubmitRequest>,        check_parsed<v1::SubmitSweepRequest>,
    check_parsed<v1::ListJobsRequest>,      check_parsed<v1::GetJobRequest>,
    check_parsed<v1::CancelRequest>,        check_parsed<v1::RetryRequest>,
    check_parsed<v1::GetResultRequest>,     check_parsed<v1::GetStudyRequest>,
    check_parsed<v1::WatchRequest>,         check_parsed<v1::ClaimRequest>,
    check_parsed<v1::HeartbeatRequest>,     check_upload,
    check_checkpoint_upload,                check_parsed<v1::GetCheckpointRequest>,
    check_parsed<v1::ReleaseRequest>,       check_parsed<v1::ListSweepsRequest>,
    check_parsed<v1::DeleteRequest>,
};

}  // namespace

// Bytes that are no message make protobuf log each refusal: quiet, so that the fuzzer's own lines show.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  kChecks[data[0] % std::size(kChecks)](data + 1, size - 1);
  return 0;
}
