#include "unknown_command.h"

#include <algorithm>
#include <numeric>

namespace pipeflow {

std::size_t edit_distance(const std::string& from, const std::string& to) {
  // Optimal string alignment: Levenshtein with a swap of two neighbours as one edit, the commonest typo.
  std::vector<std::vector<std::size_t>> d(from.size() + 1, std::vector<std::size_t>(to.size() + 1));
  for (std::size_t i = 0; i <= from.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= to.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= from.size(); ++i) {
    for (std::size_t j = 1; j <= to.size(); ++j) {
      const std::size_t substitution = from[i - 1] == to[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + substitution});
      if (i > 1 && j > 1 && from[i - 1] == to[j - 2] && from[i - 2] == to[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[from.size()][to.size()];
}

std::string unknown_command_message(const std::string& given, const std::vector<std::string>& commands) {
  const std::string head = "unknown command '" + given + "'";
  const auto nearest = std::min_element(commands.begin(), commands.end(), [&](const auto& a, const auto& b) {
    return edit_distance(given, a) < edit_distance(given, b);
  });
  // A suggestion further than this is a different word, not a typo of it.
  const std::size_t most_edits = std::max<std::size_t>(2, given.size() / 3);
  if (nearest != commands.end() && edit_distance(given, *nearest) <= most_edits)
    return head + "; did you mean '" + *nearest + "'?";
  const std::string listed = std::accumulate(
      commands.begin(), commands.end(), std::string(),
      [](const std::string& list, const std::string& command) { return list.empty() ? command : list + ", " + command; });
  return head + "; the commands are " + listed;
}

}  // namespace pipeflow
