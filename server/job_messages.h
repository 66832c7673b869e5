#pragma once
// The store's rows as the contract's messages, and back: jobs, summaries, failures and sweep points.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "job_store.h"
#include "live_view.h"
#include "pipeflow/v1/service.pb.h"

namespace pipeflow::server {

struct JobMessageOptions {
  bool with_scenes = false;  // the scene as submitted and resolved (GetJob), not in lists
  std::filesystem::path data_dir;  // result paths are relative to it
  int max_attempts = 0;
  std::string code_version;
};

v1::Job to_message(const Job& job, const LiveView& live, const JobMessageOptions& options);

// Summaries and failures are stored as the JSON of their messages.
std::string to_json(const google::protobuf::Message& message);
// The job's stored summary; empty when it has none.
std::optional<v1::RunSummary> summary_of(const Job& job);
// Empty message when the stored text is not JSON of it (a reason written by the store itself).
v1::Failure failure_from_text(const std::string& text);

// A point's axis values as stored: "path=value" lines (a value's line breaks become spaces, which text
// format reads alike).
std::string to_text(const std::vector<v1::AxisValue>& values);
std::vector<v1::AxisValue> axis_values_from_text(const std::string& text);

std::string hash_to_text(std::uint64_t hash);

}  // namespace pipeflow::server
