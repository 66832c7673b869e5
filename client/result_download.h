#pragma once
// Downloading a job's HDF5 run file (GetResult) to a local file, whole or not at all.
#include <cstdint>
#include <filesystem>
#include <string>

#include "connection.h"

namespace pipeflow::client {

// Writes the job's file to `path` (through path.partial, renamed once complete); returns its bytes.
// Throws RpcError or ClientError.
std::uint64_t download_result(Connection& connection, const std::string& job, const std::filesystem::path& path);

}  // namespace pipeflow::client
