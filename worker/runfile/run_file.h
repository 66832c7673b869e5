#pragma once
// Reading a run file written by H5mdWriter back. Opening checks the version marks and refuses a file
// of a layout this reader does not know.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace pipeflow::runfile {

class RunFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RunFile {
 public:
  // Throws RunFileError when the file is not a pipeflow run file of a known version.
  explicit RunFile(const std::filesystem::path& path);
  ~RunFile();
  RunFile(const RunFile&) = delete;
  RunFile& operator=(const RunFile&) = delete;

  int format_version() const { return format_version_; }

  // A numeric dataset, converted to double, with its shape (empty for a scalar).
  struct Array {
    std::vector<std::uint64_t> shape;
    std::vector<double> values;  // row-major
  };
  Array read(const std::string& dataset) const;
  // Rows first, ..., first + count - 1 of a dataset along its first dimension (fewer where it ends), so
  // that a large time series can be read in pieces.
  Array read_rows(const std::string& dataset, std::uint64_t first, std::uint64_t count) const;
  std::vector<std::uint64_t> shape(const std::string& dataset) const;
  // A string dataset (a scalar, or the entries of a 1-D array).
  std::vector<std::string> read_strings(const std::string& dataset) const;
  bool exists(const std::string& path) const;

 private:
  struct Handles;
  std::unique_ptr<Handles> handles_;
  int format_version_ = 0;
};

}  // namespace pipeflow::runfile
