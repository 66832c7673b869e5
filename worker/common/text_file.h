#pragma once
// Small text helpers that every program needs: whole files and trimmed strings.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace pipeflow {

// The whole content of a file, or nothing when it cannot be read (the caller says what it was for).
std::optional<std::string> read_file(const std::filesystem::path& path);
// The same for a file that must be there (a token, a certificate): throws std::runtime_error otherwise.
std::string read_required_file(const std::filesystem::path& path);

// s without leading and trailing white space.
std::string_view trim(std::string_view s);

}  // namespace pipeflow
