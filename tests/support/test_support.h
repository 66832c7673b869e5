#pragma once
// Helpers that worker, server and service tests share: a scratch directory per test and tiny scenes that run in milliseconds.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

namespace pipeflow::testing {

// A fresh directory for one test, removed with everything in it at the end.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "pipeflow-" + std::string(info->test_suite_name()) + "-" + info->name() + "-" +
                       std::to_string(getpid());
    std::replace(name.begin(), name.end(), '/', '_');  // parameterized tests have '/' in their names
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() { std::filesystem::remove_all(path_); }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  std::filesystem::path write(const std::string& name, const std::string& content) const {
    std::ofstream(path_ / name) << content;
    return path_ / name;
  }
  // A file that only its owner may read and write (mode 0600), as the programs ask of a token file.
  std::filesystem::path write_secret(const std::string& name, const std::string& content) const {
    const std::filesystem::path path = write(name, content);
    std::filesystem::permissions(path, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
    return path;
  }

 private:
  std::filesystem::path path_;
};

// About 30 particles (Vf 0.15 in a pipe of D = 4 d, L = 10 mm) for 2 ms: a few thousand steps.
inline const char* const kTinyFlowScene = R"(# a tiny flow for tests
seed: 3
particles { fill_fraction: 0.15 }
pipe { diameter_ratio: 4 length: 0.01 }
run { duration: 0.002 }
measure { sample_interval: 0.0002 snapshot_interval: 0.001 }
)";

}  // namespace pipeflow::testing
