#include "runfile/run_file.h"

#include <algorithm>

#include "runfile/h5_handle.h"
#include "runfile/h5md_format.h"

namespace pipeflow::runfile {

namespace {
// Reads an integer array attribute of `count` values from the object at `path`.
std::vector<int> read_int_attribute(hid_t file, const char* object, const char* name, std::size_t count) {
  if (H5Aexists_by_name(file, object, name, H5P_DEFAULT) <= 0)
    throw RunFileError(std::string("not a pipeflow run file: no attribute ") + name + " on " + object);
  const h5::Attribute attribute(H5Aopen_by_name(file, object, name, H5P_DEFAULT, H5P_DEFAULT),
                                std::string("open attribute ") + name);
  const h5::Dataspace space(H5Aget_space(attribute.get()), "get an attribute's dataspace");
  if (static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())) != count)
    throw RunFileError(std::string("attribute ") + name + " has the wrong size");
  std::vector<int> values(count);
  h5::check(H5Aread(attribute.get(), H5T_NATIVE_INT, values.data()), std::string("read attribute ") + name);
  return values;
}
}  // namespace

struct RunFile::Handles {
  h5::File file;
};

RunFile::RunFile(const std::filesystem::path& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported by the exceptions
  if (H5Fis_hdf5(path.c_str()) <= 0) throw RunFileError(path.string() + " is not an HDF5 file");
  handles_ = std::make_unique<Handles>(
      Handles{h5::File(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open " + path.string())});
  const hid_t file = handles_->file.get();

  format_version_ = read_int_attribute(file, "/", kFormatVersionAttribute, 1)[0];
  if (format_version_ != kRunFileFormatVersion)
    throw RunFileError(path.string() + " has pipeflow format version " + std::to_string(format_version_) +
                       "; this reader knows version " + std::to_string(kRunFileFormatVersion));
  if (H5Lexists(file, kH5md, H5P_DEFAULT) <= 0) throw RunFileError(path.string() + " has no h5md group");
  const std::vector<int> h5md = read_int_attribute(file, kH5md, kVersionAttribute, 2);
  if (h5md[0] != kH5mdVersion[0] || h5md[1] != kH5mdVersion[1])
    throw RunFileError(path.string() + " is H5MD " + std::to_string(h5md[0]) + "." + std::to_string(h5md[1]) +
                       "; this reader knows H5MD " + std::to_string(kH5mdVersion[0]) + "." +
                       std::to_string(kH5mdVersion[1]));
}

RunFile::~RunFile() = default;

bool RunFile::exists(const std::string& path) const {
  // Each link along the path must exist before the next one can be asked about.
  const hid_t file = handles_->file.get();
  for (std::size_t end = path.find('/', 1);; end = path.find('/', end + 1)) {
    if (H5Lexists(file, path.substr(0, end).c_str(), H5P_DEFAULT) <= 0) return false;
    if (end == std::string::npos) return true;
  }
}

namespace {
h5::Dataset open_dataset(const RunFile& run, hid_t file, const std::string& path) {
  if (!run.exists(path)) throw RunFileError("no dataset " + path);
  return h5::Dataset(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open dataset " + path);
}

std::vector<hsize_t> dimensions(const h5::Dataspace& space) {
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(H5Sget_simple_extent_ndims(space.get()), 0)));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}
}  // namespace

RunFile::Array RunFile::read(const std::string& path) const {
  const h5::Dataset dataset = open_dataset(*this, handles_->file.get(), path);
  const h5::Dataspace space(H5Dget_space(dataset.get()), "get the dataspace of " + path);
  const std::vector<hsize_t> dims = dimensions(space);
  Array array{{dims.begin(), dims.end()},
              std::vector<double>(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())))};
  h5::check(H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, array.values.data()),
            "read " + path + " as numbers");
  return array;
}

std::vector<std::uint64_t> RunFile::shape(const std::string& path) const {
  const h5::Dataset dataset = open_dataset(*this, handles_->file.get(), path);
  const std::vector<hsize_t> dims = dimensions(h5::Dataspace(H5Dget_space(dataset.get()), "get the dataspace of " + path));
  return {dims.begin(), dims.end()};
}

RunFile::Array RunFile::read_rows(const std::string& path, std::uint64_t first, std::uint64_t count) const {
  const h5::Dataset dataset = open_dataset(*this, handles_->file.get(), path);
  const h5::Dataspace space(H5Dget_space(dataset.get()), "get the dataspace of " + path);
  std::vector<hsize_t> dims = dimensions(space);
  if (dims.empty()) throw RunFileError(path + " is a scalar, not rows");
  std::vector<hsize_t> start(dims.size(), 0);
  start[0] = std::min<hsize_t>(first, dims[0]);
  dims[0] = std::min<hsize_t>(count, dims[0] - start[0]);
  Array array{{dims.begin(), dims.end()}, {}};
  std::uint64_t values = 1;
  for (const hsize_t d : dims) values *= d;
  array.values.resize(values);
  if (values == 0) return array;
  h5::check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr, dims.data(), nullptr),
            "select rows of " + path);
  const h5::Dataspace memory(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                             "make a dataspace for rows of " + path);
  h5::check(H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, memory.get(), space.get(), H5P_DEFAULT, array.values.data()),
            "read rows of " + path + " as numbers");
  return array;
}

std::vector<std::string> RunFile::read_strings(const std::string& path) const {
  const h5::Dataset dataset = open_dataset(*this, handles_->file.get(), path);
  const h5::Datatype type(H5Dget_type(dataset.get()), "get the type of " + path);
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0)
    throw RunFileError(path + " is not a fixed-length string dataset");
  const h5::Dataspace space(H5Dget_space(dataset.get()), "get the dataspace of " + path);
  const std::size_t length = H5Tget_size(type.get());
  const auto count = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get()));
  std::vector<char> buffer(count * length);
  if (!buffer.empty())
    h5::check(H5Dread(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()),
              "read " + path);
  std::vector<std::string> strings;
  for (std::size_t i = 0; i < count; ++i) {
    const char* begin = buffer.data() + i * length;
    strings.emplace_back(begin, std::find(begin, begin + length, '\0'));
  }
  return strings;
}

}  // namespace pipeflow::runfile
