#include "pipeflow/v1/json_mapping.h"

#include <google/protobuf/util/json_util.h>

#include <stdexcept>

namespace pipeflow {

std::string to_json(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  std::string json;
  if (const auto status = google::protobuf::util::MessageToJsonString(message, &json, options); !status.ok())
    throw std::runtime_error("cannot print a " + message.GetTypeName() + " as JSON: " + std::string(status.message()));
  return json;
}

}  // namespace pipeflow
