#pragma once
// The size limits of what clients and workers send (service.proto's header lists them): the server
// refuses a field over its limit naming it, and the worker keeps what it sends within them.
#include <cstddef>
#include <cstdint>

namespace pipeflow::v1::limits {

inline constexpr std::size_t kIdBytes = 64;             // job, sweep and attempt ids, page tokens
inline constexpr std::size_t kWorkerIdBytes = 256;      // ClaimRequest.worker_id
inline constexpr std::size_t kCodeVersionBytes = 256;   // ClaimRequest.code_version
inline constexpr std::size_t kFailureMessageBytes = 16 << 10;  // Failure.message
inline constexpr std::size_t kSummaryBytes = 64 << 10;  // a RunSummary, serialized
inline constexpr std::size_t kReleaseReasonBytes = 1000;  // ReleaseRequest.reason
inline constexpr std::size_t kRequestIdBytes = 128;     // SubmitRequest and SubmitSweepRequest.request_id
inline constexpr std::size_t kAxisPathBytes = 256;      // SweepAxis.path
inline constexpr std::size_t kAxisTextValueBytes = 4 << 10;  // each of SweepAxis.text_values
inline constexpr std::size_t kNameBytes = 64;           // a job's or a sweep's name, a label's key
inline constexpr std::size_t kLabelValueBytes = 256;    // Label.value
inline constexpr std::size_t kMaxLabels = 32;           // labels on one job or sweep, or in one filter
inline constexpr std::uint64_t kDefaultResultFileBytes = std::uint64_t{1} << 30;  // --max-result-size

}  // namespace pipeflow::v1::limits
