#pragma once
// The summary of one run, v1::RunSummary (service.proto), printed for people; as JSON for scripts it is
// pipeflow::to_json's (pipeflow/v1/json_mapping.h), the shape of every JSON pipeflow writes.
#include <string>
#include <string_view>

#include "pipeflow/v1/service.pb.h"

namespace pipeflow::summary {

// One row per line, "  name   value" in two columns, then the derived values.
std::string to_text(const v1::RunSummary& summary);
// A row in the same columns, for what a caller prints beside the summary (pipeflow-worker run's files).
std::string text_row(std::string_view name, std::string_view value);

}  // namespace pipeflow::summary
