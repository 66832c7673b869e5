#include "common/text_file.h"

#include <cctype>
#include <fstream>

namespace pipeflow {

namespace {
std::string kind_of(std::filesystem::file_type type) {
  switch (type) {
    case std::filesystem::file_type::directory: return "a directory";
    case std::filesystem::file_type::fifo: return "a FIFO";
    case std::filesystem::file_type::socket: return "a socket";
    case std::filesystem::file_type::character: return "a character device";
    case std::filesystem::file_type::block: return "a block device";
    default: return "a special file";
  }
}

[[noreturn]] void too_large(const std::filesystem::path& path) {
  throw UnfitFileError(path, "is larger than " + std::to_string(kMaxInputFileBytes >> 20) +
                                 " MiB, the most a scene, sweep, token or certificate file may hold");
}
}  // namespace

std::optional<std::string> read_file(const std::filesystem::path& path) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (error || status.type() == std::filesystem::file_type::not_found) return std::nullopt;
  if (status.type() != std::filesystem::file_type::regular)
    throw UnfitFileError(path, "is " + kind_of(status.type()) + ", not a regular file");
  if (std::filesystem::file_size(path, error) > kMaxInputFileBytes && !error) too_large(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  // The limit holds while reading too: for a file that grew since its size was taken, or has none (/proc).
  std::string content;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    content.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (content.size() > kMaxInputFileBytes) too_large(path);
  }
  if (in.bad()) return std::nullopt;
  return content;
}

std::string read_required_file(const std::filesystem::path& path) {
  std::optional<std::string> content = read_file(path);
  if (!content) throw InputFileError("cannot read " + path.string());
  return std::move(*content);
}

void write_file_whole(const std::filesystem::path& path, std::string_view text) {
  const std::filesystem::path partial = path.string() + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!out.flush()) throw std::runtime_error("cannot write " + partial.string());
  }
  std::filesystem::rename(partial, path);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

}  // namespace pipeflow
