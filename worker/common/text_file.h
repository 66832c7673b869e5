#pragma once
// Small text helpers that every program needs: whole files and trimmed strings.
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace pipeflow {

// A file a program was given (a token, a certificate, a key) that it cannot use; what() names the file.
// The programs exit with ExitCode::bad_input for it.
class InputFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The whole content of a file, or nothing when it cannot be read (the caller says what it was for).
std::optional<std::string> read_file(const std::filesystem::path& path);
// The same for a file that must be there (a certificate, a key): throws InputFileError otherwise.
std::string read_required_file(const std::filesystem::path& path);

// s without leading and trailing white space.
std::string_view trim(std::string_view s);

}  // namespace pipeflow
