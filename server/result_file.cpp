#include "result_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>

#include "common/fnv1a.h"

namespace pipeflow::server {
namespace {

Status io_error(const std::string& what, const std::filesystem::path& path) {
  return Status(StatusCode::internal, what + " " + path.string() + ": " + std::strerror(errno));
}

Status sync_directory(const std::filesystem::path& directory) {
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return io_error("cannot open", directory);
  const int result = ::fsync(fd);
  ::close(fd);
  return result == 0 ? Status() : io_error("cannot fsync", directory);
}

}  // namespace

IncomingFile::IncomingFile(std::filesystem::path final_path)
    : final_path_(std::move(final_path)), digest_(kFnv1aOffsetBasis) {
  temporary_path_ = final_path_;
  temporary_path_ += ".partial";
}

IncomingFile::~IncomingFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) ::unlink(temporary_path_.c_str());
}

Status IncomingFile::append(std::uint64_t offset, std::string_view data) {
  if (offset != size_) {
    return Status(StatusCode::invalid_argument, "result_chunk.offset is " + std::to_string(offset) + "; expected " +
                                                    std::to_string(size_) + " (chunks come in order)");
  }
  if (fd_ < 0) {
    fd_ = ::open(temporary_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (fd_ < 0) return io_error("cannot create", temporary_path_);
  }
  for (std::size_t written = 0; written < data.size();) {
    const ssize_t n = ::write(fd_, data.data() + written, data.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return io_error("cannot write", temporary_path_);
    written += static_cast<std::size_t>(n);
  }
  size_ += data.size();
  digest_ = fnv1a64(data, digest_);
  return Status();
}

Status IncomingFile::commit(std::uint64_t size, std::uint64_t digest) {
  if (size != size_) {
    return Status(StatusCode::invalid_argument, "end.result_size is " + std::to_string(size) + " but " +
                                                    std::to_string(size_) + " bytes came");
  }
  if (digest != digest_) return Status(StatusCode::invalid_argument, "end.result_digest does not match the bytes");
  if (fd_ < 0) return Status(StatusCode::invalid_argument, "no result file came (result_size 0)");
  if (::fsync(fd_) != 0) return io_error("cannot fsync", temporary_path_);
  ::close(fd_);
  fd_ = -1;
  if (::rename(temporary_path_.c_str(), final_path_.c_str()) != 0) return io_error("cannot rename", temporary_path_);
  committed_ = true;
  if (Status synced = sync_directory(final_path_.parent_path()); !synced.ok()) {
    remove_committed();
    return synced;
  }
  return Status();
}

void IncomingFile::remove_committed() {
  if (committed_) ::unlink(final_path_.c_str());
  committed_ = false;
}

Status send_file(const std::filesystem::path& path, grpc::ServerWriter<v1::ResultChunk>& writer,
                 const grpc::ServerContext& context) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return Status(StatusCode::internal, "the stored file " + path.string() + " is missing");
  std::string buffer(kMaxResultChunkBytes, '\0');
  v1::ResultChunk chunk;
  std::uint64_t offset = 0;
  while (file.read(buffer.data(), static_cast<std::streamsize>(buffer.size())) || file.gcount() > 0) {
    chunk.set_offset(offset);
    chunk.set_data(buffer.data(), static_cast<std::size_t>(file.gcount()));
    if (context.IsCancelled() || !writer.Write(chunk)) return Status(StatusCode::cancelled, "the caller went away");
    offset += static_cast<std::uint64_t>(file.gcount());
  }
  if (file.bad()) return Status(StatusCode::internal, "cannot read " + path.string());
  return Status();
}

}  // namespace pipeflow::server
