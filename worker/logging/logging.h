#pragma once
// The log lines of pipeflow-server and pipeflow-worker serve, written through spdlog's default logger:
//
//   2026-12-17T21:28:24.123Z info pipeflow-server: serving /data on 127.0.0.1:50051 (...)
//
// the time (ISO 8601, UTC, milliseconds), the level, the component (the program, and a worker's ID) and
// the message. What a command prints as its result (a table, JSON, the progress bar) is no log line.
#include <spdlog/spdlog.h>

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace pipeflow::logging {

// The levels --log-level takes, from the most said to nothing; a level shows its own lines and those above.
inline const std::vector<std::string> kLevelNames{"trace", "debug", "info", "warn", "error", "off"};
inline constexpr const char* kDefaultLevel = "info";

// A log file that rotates by size: when a line would take it over max_bytes, FILE becomes FILE.1 (spdlog
// puts the number before the extension: worker-1.1.log), FILE.1 becomes FILE.2 and so on, and the
// oldest beyond max_files (the current file among them) is removed.
struct RotatingFile {
  std::filesystem::path path;
  std::size_t max_bytes = std::size_t{10} << 20;
  std::size_t max_files = 5;
};

// Makes spdlog's default logger write `component`'s lines at `level` (one of kLevelNames) and above to
// stderr, or to `file`. Every line is flushed as it is written: a process killed loses none.
void setup_logging(const std::string& component, const std::string& level,
                   const std::optional<RotatingFile>& file = std::nullopt);

// Whether setup_logging was called: the error that ends the program is then a log line too.
bool logging_is_set_up();

}  // namespace pipeflow::logging
