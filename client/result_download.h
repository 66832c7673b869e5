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

// A job's run file fetched into a temporary file, for reading; the file goes with this object.
class FetchedResult {
 public:
  FetchedResult(Connection& connection, const std::string& job);
  ~FetchedResult();
  FetchedResult(const FetchedResult&) = delete;
  FetchedResult& operator=(const FetchedResult&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace pipeflow::client
