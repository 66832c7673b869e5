#pragma once
// Run files compared dataset by dataset, bit for bit (exact restart, runs through the service).
#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <map>
#include <string>

namespace pipeflow::testing {

// Every dataset of a file, by path, as the bytes of its values in their native type; wall times are in
// none of them (the summary has them).
inline std::map<std::string, std::string> datasets(const std::filesystem::path& path) {
  std::map<std::string, std::string> found;
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(file, 0) << path;
  auto visit = [](hid_t root, const char* name, const H5O_info_t* info, void* data) -> herr_t {
    if (info->type != H5O_TYPE_DATASET) return 0;
    const hid_t dataset = H5Dopen2(root, name, H5P_DEFAULT);
    const hid_t type = H5Dget_type(dataset);
    const hid_t native = H5Tget_native_type(type, H5T_DIR_ASCEND);
    const hid_t space = H5Dget_space(dataset);
    std::string bytes(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)) * H5Tget_size(native), '\0');
    if (!bytes.empty()) H5Dread(dataset, native, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
    (*static_cast<std::map<std::string, std::string>*>(data))[name] = bytes;
    H5Sclose(space);
    H5Tclose(native);
    H5Tclose(type);
    H5Dclose(dataset);
    return 0;
  };
  H5Ovisit2(file, H5_INDEX_NAME, H5_ITER_NATIVE, visit, &found, H5O_INFO_BASIC);
  H5Fclose(file);
  return found;
}

inline void expect_same_datasets(const std::filesystem::path& expected, const std::filesystem::path& actual) {
  const auto a = datasets(expected), b = datasets(actual);
  ASSERT_GT(a.size(), 20u);
  for (const auto& [name, bytes] : a) {
    const auto other = b.find(name);
    ASSERT_NE(other, b.end()) << name << " is missing";
    EXPECT_TRUE(bytes == other->second) << name << " differs";
  }
  EXPECT_EQ(a.size(), b.size());
}

}  // namespace pipeflow::testing
