// The log lines of real pipeflow-server and pipeflow-worker processes (worker/logging/logging.h): time,
// level and component on every line, --log-level, and a local worker's log rotated by size.
#include <algorithm>
#include <regex>
#include <sstream>

#include "service_harness.h"
#include "support/test_support.h"

namespace pipeflow::testing {
namespace {

using testing::kTinyFlowScene;
using testing::ScratchDir;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// "TIME LEVEL COMPONENT: MESSAGE", the time in ISO 8601, UTC, with milliseconds.
bool is_log_line(const std::string& line, const std::string& component) {
  static const std::regex form(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z (trace|debug|info|warning|error) (.+?): .+)");
  std::smatch match;
  return std::regex_match(line, match, form) && std::regex_match(match[2].str(), std::regex(component));
}

std::string level_of(const std::string& line) { return line.substr(25, line.find(' ', 25) - 25); }

std::string run_tiny_job(const ScratchDir& dir, const Server& server) {
  Cli pipeflow(dir, server.address());
  const CommandResult submitted = pipeflow({"submit", dir.write("tiny.scene", kTinyFlowScene).string()});
  EXPECT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string job = submitted.out.substr(0, submitted.out.find('\n'));
  const CommandResult watched = pipeflow({"watch", job});
  EXPECT_EQ(watched.exit_code, 0) << watched.err << server.log();
  return job;
}

// A local worker at --log-level trace (the server's, passed on: a line per sample) logs to
// logs/worker-1.log in files of 300 bytes, 3 kept: a job's lines rotate it several times, and it keeps 3
// files of at most 300 bytes.
TEST(Logs, EveryLineIsTimedAndALocalWorkersLogRotates) {
  ScratchDir dir;
  Server server(dir / "data",
                {"--local-workers", "1", "--log-level", "trace", "--worker-log-size", "300", "--worker-log-files",
                 "3"});
  const std::string job = run_tiny_job(dir, server);
  server.stop();

  const std::vector<std::string> server_lines = lines_of(server.log());
  ASSERT_FALSE(server_lines.empty());
  for (const std::string& line : server_lines) EXPECT_TRUE(is_log_line(line, "pipeflow-server")) << line;
  const auto success = [&](const std::string& line) {
    return line.ends_with(" pipeflow-server: " + job + " succeeded");
  };
  EXPECT_TRUE(std::any_of(server_lines.begin(), server_lines.end(), success)) << server.log();

  const std::filesystem::path logs = server.data_dir() / "logs";
  std::vector<std::string> log_files;
  std::size_t worker_lines = 0;
  bool trace_line = false;
  for (const auto& entry : std::filesystem::directory_iterator(logs)) {
    const std::string name = entry.path().filename().string();
    if (!name.ends_with(".log")) continue;
    log_files.push_back(name);
    EXPECT_LE(entry.file_size(), 300u) << name;
    for (const std::string& line : lines_of(read_text(entry.path()))) {
      EXPECT_TRUE(is_log_line(line, R"(pipeflow-worker [^ ]+:\d+)")) << name << ": " << line;
      trace_line = trace_line || level_of(line) == "trace";
      ++worker_lines;
    }
  }
  std::sort(log_files.begin(), log_files.end());
  EXPECT_EQ(log_files, (std::vector<std::string>{"worker-1.1.log", "worker-1.2.log", "worker-1.log"}))
      << "the worker's log did not rotate past its 3 files";
  EXPECT_GE(worker_lines, 3u);
  EXPECT_TRUE(trace_line) << "the local worker did not take the server's --log-level trace";
}

// --log-level warn: the server logs its errors (a local worker it cannot start) and no info line.
TEST(Logs, TheServersLogLevelLeavesOutTheLinesBelowIt) {
  ScratchDir dir;
  Server server(dir / "data", {"--log-level", "warn", "--local-workers", "1", "--worker-program",
                               (dir / "no-such-worker").string()});
  EXPECT_TRUE(wait_until([&] { return server.log().find("cannot start") != std::string::npos; },
                         std::chrono::seconds(20)))
      << server.log();
  server.stop();
  const std::vector<std::string> lines = lines_of(server.log());
  ASSERT_FALSE(lines.empty());
  for (const std::string& line : lines) {
    EXPECT_TRUE(is_log_line(line, "pipeflow-server")) << line;
    EXPECT_TRUE(level_of(line) == "warning" || level_of(line) == "error") << line;
  }
}

// pipeflow-worker serve --log-level: at warn its unreachable server is logged and its start is not; at
// error neither is.
TEST(Logs, TheWorkersLogLevelLeavesOutTheLinesBelowIt) {
  ScratchDir dir;
  const auto serve = [&](const std::string& level) {
    return run_command({PIPEFLOW_WORKER, "serve", "--server", "127.0.0.1:1", "--exit-when-idle", "1", "--log-level",
                        level},
                       dir / ("worker-" + level));
  };
  const CommandResult warn = serve("warn");
  EXPECT_EQ(warn.exit_code, 0) << warn.err;
  const std::vector<std::string> lines = lines_of(warn.err);
  ASSERT_EQ(lines.size(), 1u) << warn.err;
  EXPECT_TRUE(is_log_line(lines[0], R"(pipeflow-worker [^ ]+:\d+)")) << lines[0];
  EXPECT_EQ(level_of(lines[0]), "warning") << lines[0];
  EXPECT_NE(lines[0].find("cannot reach 127.0.0.1:1"), std::string::npos) << lines[0];

  const CommandResult error = serve("error");
  EXPECT_EQ(error.exit_code, 0) << error.err;
  EXPECT_EQ(error.err, "");
}

TEST(Logs, AnUnknownLogLevelIsAUsageError) {
  ScratchDir dir;
  EXPECT_EQ(run_command({PIPEFLOW_SERVER, "--data", (dir / "data").string(), "--log-level", "loud"}, dir / "server")
                .exit_code,
            2);
  EXPECT_EQ(run_command({PIPEFLOW_WORKER, "serve", "--server", "127.0.0.1:1", "--log-level", "loud"}, dir / "worker")
                .exit_code,
            2);
  EXPECT_EQ(run_command({PIPEFLOW_SERVER, "--data", (dir / "data").string(), "--worker-log-files", "0"}, dir / "files")
                .exit_code,
            2);
}

}  // namespace
}  // namespace pipeflow::testing
