#pragma once
// Small text helpers that every program needs: whole files and trimmed strings.
#include <cstdint>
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

// A file that is not one the programs read whole: what() names the file and the reason, reason()
// gives the reason alone ("is a FIFO, not a regular file") for a caller that names the file itself.
class UnfitFileError : public InputFileError {
 public:
  UnfitFileError(const std::filesystem::path& path, std::string reason)
      : InputFileError(path.string() + " " + reason), reason_(std::move(reason)) {}
  const std::string& reason() const { return reason_; }

 private:
  std::string reason_;
};

// The largest file the programs read whole (a scene, a sweep, a token, a certificate): a scene of
// about 200,000 explicit bodies. A larger file is a mistake (a run file given as a scene, /dev/zero),
// not something to hold in memory.
inline constexpr std::uintmax_t kMaxInputFileBytes = std::uintmax_t{64} << 20;

// The whole content of a file, or nothing when it cannot be read (the caller says what it was for).
// Throws UnfitFileError for one that is not a regular file (a FIFO would block the reader, a device
// never ends) or is larger than kMaxInputFileBytes.
std::optional<std::string> read_file(const std::filesystem::path& path);
// The same for a file that must be there (a certificate, a key): throws InputFileError otherwise.
std::string read_required_file(const std::filesystem::path& path);

// Writes `text` to `path` under a temporary name first (PATH.partial), then renames it, so that a file
// under the final name is always whole. Throws std::runtime_error when it cannot be written.
void write_file_whole(const std::filesystem::path& path, std::string_view text);

// s without leading and trailing white space.
std::string_view trim(std::string_view s);

}  // namespace pipeflow
