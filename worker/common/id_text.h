#pragma once
// Job and sweep ids as the service writes them: a letter and a number, "j42" and "s3". The server reads
// them and keeps names from looking like them; the client tells an id from a sweep's name by the same
// rule.
#include <charconv>
#include <cstdint>
#include <optional>
#include <string_view>

namespace pipeflow {

// The number of the id `text` with the given letter ('j' or 's'), or none: no leading zero, and at most
// 18 digits, so that every id fits an int64.
inline std::optional<std::int64_t> id_number(std::string_view text, char letter) {
  if (text.size() < 2 || text.size() > 19 || text[0] != letter || text[1] < '1' || text[1] > '9') return std::nullopt;
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(text.data() + 1, text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

}  // namespace pipeflow
