#pragma once
// A result file arriving in pieces: written under a temporary name, checked against the size and digest
// the worker sends, flushed to disk and only then renamed to its final name, so that a crash never
// leaves a partial file where a result is expected. Removed unless committed. And a stored file sent
// back in pieces.
#include <grpcpp/grpcpp.h>
#include <grpcpp/support/sync_stream.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>

#include "pipeflow/v1/service.pb.h"
#include "status.h"

namespace pipeflow::server {

// The largest piece of a result file in one message, either way (service.proto: at most 1 MiB).
inline constexpr std::size_t kMaxResultChunkBytes = 1 << 20;

class IncomingFile {
 public:
  explicit IncomingFile(std::filesystem::path final_path);
  ~IncomingFile();
  IncomingFile(const IncomingFile&) = delete;
  IncomingFile& operator=(const IncomingFile&) = delete;

  // Pieces must come in order: offset equal to the bytes received so far.
  Status append(std::uint64_t offset, std::string_view data);
  // Checks size and digest (64-bit FNV-1a), fsyncs the file, renames it and fsyncs the directory.
  Status commit(std::uint64_t size, std::uint64_t digest);
  // Drops a committed file again (its row could not be written).
  void remove_committed();

  std::uint64_t size() const { return size_; }
  const std::filesystem::path& final_path() const { return final_path_; }

 private:
  std::filesystem::path final_path_;
  std::filesystem::path temporary_path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
  std::uint64_t digest_;
  bool committed_ = false;
};

// Streams a stored file as ResultChunks of at most kMaxResultChunkBytes, in order. CANCELLED when the
// caller went away, INTERNAL when the file cannot be read.
Status send_file(const std::filesystem::path& path, grpc::ServerWriter<v1::ResultChunk>& writer,
                 const grpc::ServerContext& context);

}  // namespace pipeflow::server
