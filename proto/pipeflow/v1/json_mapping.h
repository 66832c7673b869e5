#pragma once
// The one JSON shape pipeflow writes: protobuf's JSON mapping of a pipeflow.v1 message, with the same
// options everywhere (pipeflow-worker run --json, every pipeflow -o json, the summaries and failures the
// server stores), so that a summary reads alike wherever it comes from.
#include <google/protobuf/message.h>

#include <string>

namespace pipeflow {

// The message as one line of JSON in protobuf's JSON mapping:
// - keys are the proto's field names ("mass_flux_z0", not "massFluxZ0");
// - every field without presence is printed, at its default when unset (0, "", false, [], the enum's
//   first name), so that scripts need no defaults;
// - fields with presence are left out when unset: proto3 `optional` scalars (RunSummary.jam_time,
//   Job.checkpoint_step, FittedParameter.paper, ...) and messages (Job.summary before the job succeeded);
// - 64-bit integers (int64, uint64, fixed64) are strings, "steps": "249836"; 32-bit ones are numbers;
// - enums are their names, "state": "SUCCEEDED"; Timestamps RFC 3339 strings; NaN and Inf "NaN",
//   "Infinity", "-Infinity".
// Throws std::runtime_error if the message cannot be printed (a string that is not UTF-8).
std::string to_json(const google::protobuf::Message& message);

}  // namespace pipeflow
