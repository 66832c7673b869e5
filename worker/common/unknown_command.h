#pragma once
// A mistyped subcommand (`pipeflow sumbit`): CLI11 only says that a subcommand is required; the
// programs name the word they did not know and the nearest command instead.
#include <string>
#include <vector>

namespace pipeflow {

// Edits (insertions, deletions, substitutions, swaps of neighbours) that turn one word into the other.
std::size_t edit_distance(const std::string& from, const std::string& to);

// "unknown command 'sumbit'; did you mean 'submit'?" with the nearest of `commands` when it is a few edits
// away, else "unknown command 'xyz'; the commands are a, b, c".
std::string unknown_command_message(const std::string& given, const std::vector<std::string>& commands);

}  // namespace pipeflow
