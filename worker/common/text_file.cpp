#include "common/text_file.h"

#include <cctype>
#include <fstream>
#include <sstream>

namespace pipeflow {

std::optional<std::string> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return content.str();
}

std::string read_required_file(const std::filesystem::path& path) {
  std::optional<std::string> content = read_file(path);
  if (!content) throw InputFileError("cannot read " + path.string());
  return std::move(*content);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

}  // namespace pipeflow
