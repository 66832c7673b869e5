#pragma once
// A result file arriving in pieces: written under a temporary name, checked against the size and digest
// the worker sends, flushed to disk and only then renamed to its final name, so that a crash never
// leaves a partial file where a result is expected. Removed unless committed.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string_view>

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

// Reads a stored file in pieces of at most kMaxResultChunkBytes and hands each, with its offset, to
// `send`, which returns false to stop (the caller went away: CANCELLED). INTERNAL when it cannot be read.
Status send_file(const std::filesystem::path& path,
                 const std::function<bool(std::uint64_t offset, std::string_view piece)>& send);

}  // namespace pipeflow::server
