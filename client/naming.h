#pragma once
// Names and labels on the command line: --name and --label key=value of the commands that submit or
// filter, how jobs and sweeps show them, and a sweep's name where its id is taken.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "connection.h"
#include "pipeflow/v1/service.pb.h"

namespace pipeflow::client {

struct NamingOptions {
  std::string name;
  std::vector<std::string> labels;  // key=value
};

// Adds --name and --label (repeatable) to a command, with the help of each.
void add_naming_options(CLI::App& command, NamingOptions& options, const std::string& name_help,
                        const std::string& label_help);
// The labels of --label key=value, in the order given; bad input (exit 2) for one without '='. The
// server checks the rest (service.proto's Label).
void set_labels(const std::vector<std::string>& assignments, google::protobuf::RepeatedPtrField<v1::Label>& labels);
// "campaign=helix, owner=ana".
std::string labels_text(const google::protobuf::RepeatedPtrField<v1::Label>& labels);
// A job or sweep id as given ("j42", "s3"), or else the id of the sweep of that name (a sweep's name is
// unique); not found (exit 3) when no sweep has it.
std::string id_or_sweep_name(Connection& connection, const std::string& text);

}  // namespace pipeflow::client
