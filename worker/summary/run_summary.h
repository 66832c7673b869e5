#pragma once
// The summary of one run, v1::RunSummary (service.proto), printed for people or as JSON for scripts.
#include <string>
#include <string_view>

#include "pipeflow/v1/service.pb.h"

namespace pipeflow::summary {

// One row per line, "  name   value" in two columns, then the derived values.
std::string to_text(const v1::RunSummary& summary);
// A row in the same columns, for what a caller prints beside the summary (pipeflow-worker run's files).
std::string text_row(std::string_view name, std::string_view value);

// protobuf's JSON mapping, indented: proto field names, fields at their default values included (so
// that scripts need no defaults), 64-bit integers as strings, jam_time left out when unset.
std::string to_json(const v1::RunSummary& summary);

}  // namespace pipeflow::summary
