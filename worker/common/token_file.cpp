#include "common/token_file.h"

#include <cstdio>

#include "common/text_file.h"

namespace pipeflow {

std::string read_token_file(const std::filesystem::path& path) {
  std::error_code error;
  const std::filesystem::perms permissions = std::filesystem::status(path, error).permissions();
  if (error) throw InputFileError("cannot read the token file " + path.string() + ": " + error.message());
  using std::filesystem::perms;
  constexpr perms kOpenToOthers = perms::group_read | perms::group_write | perms::others_read | perms::others_write;
  if ((permissions & kOpenToOthers) != perms::none) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(permissions & perms::mask));
    throw InputFileError("the token file " + path.string() + " is open to others than its owner (mode " + mode +
                         "); restrict it: chmod 600 " + path.string());
  }
  const std::optional<std::string> content = read_file(path);
  if (!content) throw InputFileError("cannot read the token file " + path.string());
  std::string token(trim(*content));
  if (token.empty()) throw InputFileError("the token file " + path.string() + " is empty");
  return token;
}

}  // namespace pipeflow
