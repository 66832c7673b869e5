#pragma once
// Token files, the shared secrets of pipeflow-server, pipeflow-worker and pipeflow: read alike by all
// three, and refused when others than their owner may read or write them.
#include <filesystem>
#include <string>

namespace pipeflow {

// The secret in a token file, trimmed. Throws InputFileError (common/text_file.h) when the file cannot be
// read, is empty, or may be read or written by its group or others (the message says `chmod 600`).
std::string read_token_file(const std::filesystem::path& path);

}  // namespace pipeflow
