#pragma once
// An option that takes one of a few names, each standing for a value (-o json, --state running).
#include <CLI/CLI.hpp>
#include <string>
#include <utility>
#include <vector>

namespace pipeflow::client {

template <class T>
CLI::Option* add_choice_option(CLI::App& command, const std::string& flags,
                               std::vector<std::pair<std::string, T>> choices, T& target,
                               const std::string& description) {
  std::vector<std::string> names;
  for (const auto& choice : choices) names.push_back(choice.first);
  return command
      .add_option_function<std::string>(
          flags,
          [choices, &target](const std::string& name) {
            for (const auto& [known, value] : choices)
              if (name == known) target = value;
          },
          description)
      ->check(CLI::IsMember(names));
}

}  // namespace pipeflow::client
