#pragma once
// For the programs' main: the message for a mistyped subcommand, from what CLI11 left unparsed.
#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "common/unknown_command.h"

namespace pipeflow {

// After a ParseError: the message when no subcommand was given but a word that is none was, else none.
inline std::optional<std::string> unknown_subcommand(const CLI::App& app) {
  const std::vector<const CLI::App*> commands =
      app.get_subcommands([](const CLI::App* command) { return !command->get_group().empty(); });
  if (commands.empty() || !app.get_subcommands().empty()) return std::nullopt;
  const std::vector<std::string> left = app.remaining();
  if (left.empty() || left.front().starts_with('-')) return std::nullopt;
  std::vector<std::string> names;
  for (const CLI::App* command : commands) names.push_back(command->get_name());
  return unknown_command_message(left.front(), names);
}

}  // namespace pipeflow
