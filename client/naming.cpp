#include "naming.h"

#include "common/id_text.h"
#include "errors.h"

namespace pipeflow::client {

void add_naming_options(CLI::App& command, NamingOptions& options, const std::string& name_help,
                        const std::string& label_help) {
  command.add_option("--name", options.name, name_help);
  command.add_option("--label", options.labels, label_help + " (repeatable)")->allow_extra_args(false);
}

void set_labels(const std::vector<std::string>& assignments, google::protobuf::RepeatedPtrField<v1::Label>& labels) {
  for (const std::string& assignment : assignments) {
    const auto equals = assignment.find('=');
    if (equals == std::string::npos)
      throw ClientError(ExitCode::bad_input, "--label " + assignment + ": expected key=value");
    v1::Label& label = *labels.Add();
    label.set_key(assignment.substr(0, equals));
    label.set_value(assignment.substr(equals + 1));
  }
}

std::string labels_text(const google::protobuf::RepeatedPtrField<v1::Label>& labels) {
  std::string text;
  for (const v1::Label& label : labels) text += (text.empty() ? "" : ", ") + label.key() + "=" + label.value();
  return text;
}

std::string id_or_sweep_name(Connection& connection, const std::string& text) {
  if (id_number(text, 'j') || id_number(text, 's')) return text;
  v1::ListSweepsRequest request;
  request.set_name(text);
  const v1::ListSweepsResponse found = connection.call(&v1::Pipeflow::StubInterface::ListSweeps, request);
  if (found.sweeps_size() == 0)
    throw ClientError(ExitCode::not_found, "no sweep is named " + text + ", and it is no id (j42, s3)");
  return found.sweeps(0).id();
}

}  // namespace pipeflow::client
