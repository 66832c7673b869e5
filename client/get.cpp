// pipeflow get JOB -o FILE.h5: downloads a job's HDF5 run file.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "commands.h"
#include "connection.h"
#include "output.h"

namespace pipeflow::client {

namespace {
struct GetOptions {
  std::string job;
  std::string output;
};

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

void run_get(const ClientOptions& client, const GetOptions& options) {
  v1::GetResultRequest request;
  request.set_job_id(options.job);
  Connection connection(client);
  PartialFile file(options.output);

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
                            std::to_string(written) + " was next; " + options.output + " is not written");
    }
    file.write(chunk.data());
    written += chunk.data().size();
  }
  throw_if_error(reader->Finish());
  file.commit();
  std::cerr << "wrote " << written << " bytes to " << options.output << '\n';
}
}  // namespace

void add_get_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<GetOptions>();
  CLI::App* get = app.add_subcommand("get", "Download a job's HDF5 run file");
  get->add_option("job", options->job, "Job id, e.g. j42")->required();
  get->add_option("-o,--output", options->output, "The file to write, e.g. run.h5 (replaced if it exists)")
      ->required();
  get->callback([&client, options] { run_get(client, *options); });
}

}  // namespace pipeflow::client
