#include "result_download.h"

#include <unistd.h>

#include <fstream>

#include "errors.h"

namespace pipeflow::client {

namespace {
// The download goes to FILE.partial, renamed to FILE once complete: a file under the final name is
// always whole. Removed when the download fails.
class PartialFile {
 public:
  explicit PartialFile(const std::filesystem::path& final_path)
      : final_path_(final_path),
        partial_path_(final_path.string() + ".partial"),
        out_(partial_path_, std::ios::binary | std::ios::trunc) {
    if (!out_) throw ClientError(ExitCode::other, "cannot write " + partial_path_.string());
  }
  PartialFile(const PartialFile&) = delete;
  PartialFile& operator=(const PartialFile&) = delete;
  ~PartialFile() {
    if (committed_) return;
    out_.close();
    std::error_code ignored;
    std::filesystem::remove(partial_path_, ignored);
  }

  void write(const std::string& data) {
    if (!out_.write(data.data(), static_cast<std::streamsize>(data.size())))
      throw ClientError(ExitCode::other, "cannot write " + partial_path_.string());
  }

  void commit() {
    out_.close();
    if (out_.fail()) throw ClientError(ExitCode::other, "cannot write " + partial_path_.string());
    std::error_code error;
    std::filesystem::rename(partial_path_, final_path_, error);
    if (error)
      throw ClientError(ExitCode::other, "cannot rename " + partial_path_.string() + " to " +
                                             final_path_.string() + ": " + error.message());
    committed_ = true;
  }

 private:
  std::filesystem::path final_path_, partial_path_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace

std::uint64_t download_result(Connection& connection, const std::string& job, const std::filesystem::path& path) {
  v1::GetResultRequest request;
  request.set_job_id(job);
  PartialFile file(path);

  // The whole download runs under the --timeout deadline.
  grpc::ClientContext context;
  connection.authorize(context);
  context.set_deadline(std::chrono::system_clock::now() + connection.timeout());
  const auto reader = connection.stub().GetResult(&context, request);
  v1::ResultChunk chunk;
  std::uint64_t written = 0;
  while (reader->Read(&chunk)) {
    if (chunk.offset() != written) {
      context.TryCancel();
      reader->Finish();
      throw ClientError(ExitCode::other,
                        "the server sent a piece at offset " + std::to_string(chunk.offset()) + " where " +
                            std::to_string(written) + " was next; " + path.string() + " is not written");
    }
    file.write(chunk.data());
    written += chunk.data().size();
  }
  throw_if_error(reader->Finish());
  file.commit();
  return written;
}

FetchedResult::FetchedResult(Connection& connection, const std::string& job)
    : path_(std::filesystem::temp_directory_path() /
            ("pipeflow-" + job + "-" + std::to_string(getpid()) + ".h5")) {
  download_result(connection, job, path_);
}

FetchedResult::~FetchedResult() {
  std::error_code ignored;
  std::filesystem::remove(path_, ignored);
}

}  // namespace pipeflow::client
