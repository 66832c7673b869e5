// The log setup of worker/logging/: the line's time, level and component, the level's filter, and a log
// file that rotates by size, keeping at most its number of files, none over its size.
#include "logging/logging.h"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "support/test_support.h"

namespace pipeflow::logging {
namespace {

using testing::ScratchDir;

std::vector<std::string> lines_of(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// ISO 8601 in UTC with milliseconds, the level, the component, the message.
const std::regex kLine(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z (trace|debug|info|warning|error) (.+?): (.*))");

TEST(Logging, ALineCarriesTheTimeTheLevelAndTheComponent) {
  ScratchDir dir;
  setup_logging("pipeflow-worker host:42", "info", RotatingFile{.path = dir / "w.log"});
  spdlog::info("serving {}", "127.0.0.1:1");
  spdlog::warn("cannot reach it");
  const std::vector<std::string> lines = lines_of(dir / "w.log");  // flushed at once: no need to close
  ASSERT_EQ(lines.size(), 2u);
  std::smatch match;
  ASSERT_TRUE(std::regex_match(lines[0], match, kLine)) << lines[0];
  EXPECT_EQ(match[1], "info");
  EXPECT_EQ(match[2], "pipeflow-worker host:42");
  EXPECT_EQ(match[3], "serving 127.0.0.1:1");
  ASSERT_TRUE(std::regex_match(lines[1], match, kLine)) << lines[1];
  EXPECT_EQ(match[1], "warning");
  EXPECT_TRUE(logging_is_set_up());
}

TEST(Logging, TheLevelLeavesOutTheLinesBelowIt) {
  ScratchDir dir;
  setup_logging("pipeflow-server", "warn", RotatingFile{.path = dir / "s.log"});
  spdlog::debug("a debug line");
  spdlog::info("an info line");
  spdlog::warn("a warning");
  spdlog::error("an error");
  const std::vector<std::string> lines = lines_of(dir / "s.log");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_TRUE(lines[0].ends_with(" warning pipeflow-server: a warning")) << lines[0];
  EXPECT_TRUE(lines[1].ends_with(" error pipeflow-server: an error")) << lines[1];
}

TEST(Logging, AnUnknownLevelIsRefused) {
  EXPECT_THROW(setup_logging("pipeflow-server", "loud"), std::invalid_argument);
}

// 2000 lines of about 100 bytes into files of 1000 bytes, 3 kept: the log holds the last few lines,
// in w.log, w.1.log and w.2.log, each at most 1000 bytes, and nothing else.
TEST(Logging, ARotatingLogKeepsAtMostItsFilesOfAtMostItsSize) {
  ScratchDir dir;
  const RotatingFile rotation{.path = dir / "logs" / "w.log", .max_bytes = 1000, .max_files = 3};
  std::filesystem::create_directories(rotation.path.parent_path());
  setup_logging("pipeflow-worker host:42", "info", rotation);
  const std::string padding(60, '.');
  for (int i = 0; i < 2000; ++i) spdlog::info("line {} {}", i, padding);

  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(rotation.path.parent_path())) {
    names.push_back(entry.path().filename().string());
    EXPECT_LE(entry.file_size(), rotation.max_bytes) << entry.path();
    EXPECT_GT(entry.file_size(), rotation.max_bytes / 2) << entry.path() << ": filled before it rotated";
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"w.1.log", "w.2.log", "w.log"}));
  const std::vector<std::string> newest = lines_of(rotation.path);
  ASSERT_FALSE(newest.empty());
  EXPECT_TRUE(newest.back().ends_with("line 1999 " + padding)) << newest.back();
  // The older files hold the lines just before, in order: nothing lost between them.
  const std::vector<std::string> older = lines_of(dir / "logs" / "w.1.log");
  ASSERT_FALSE(older.empty());
  const int first_newest = std::stoi(newest.front().substr(newest.front().find("line ") + 5));
  EXPECT_TRUE(older.back().find("line " + std::to_string(first_newest - 1) + " ") != std::string::npos)
      << older.back();
}

}  // namespace
}  // namespace pipeflow::logging
