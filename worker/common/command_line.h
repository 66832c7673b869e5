#pragma once
// For the programs' command lines (CLI11): the message for a mistyped subcommand, from what CLI11 left
// unparsed, the check that gives a server address its port, and number checks whose refusals read well.
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <optional>
#include <string>

#include "common/server_address.h"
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

// A transform for an address option (address_with_port): a usage error (exit 2) that names the
// environment variable `envname` when the value came from there.
inline CLI::Validator server_address_check(PortZero port_zero = PortZero::refused, const char* envname = nullptr) {
  return CLI::Validator(
      [port_zero, envname](std::string& value) -> std::string {
        try {
          value = address_with_port(value, port_zero);
          return {};
        } catch (const ServerAddressError& e) {
          const char* from_environment = envname ? std::getenv(envname) : nullptr;
          return from_environment && value == from_environment ? std::string(envname) + "=" + e.what() : e.what();
        }
      },
      "");
}

// Instead of CLI11's PositiveNumber and NonNegativeNumber, whose refusals print the largest double.
inline CLI::Validator number_check(bool zero_allowed) {
  return CLI::Validator(
      [zero_allowed](std::string& value) -> std::string {
        double number = 0;
        if (!CLI::detail::lexical_cast(value, number)) return "'" + value + "' is not a number";
        if (number > 0 || (zero_allowed && number == 0)) return {};
        return value + (zero_allowed ? " is below 0" : " is not above 0");
      },
      zero_allowed ? "NONNEGATIVE" : "POSITIVE");
}
inline const CLI::Validator kPositiveNumber = number_check(false);
inline const CLI::Validator kNonNegativeNumber = number_check(true);

}  // namespace pipeflow
