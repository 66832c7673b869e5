#include "logging/logging.h"

#include <spdlog/sinks/rotating_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>

#include <atomic>
#include <stdexcept>

namespace pipeflow::logging {
namespace {
std::atomic<bool> set_up{false};
}  // namespace

void setup_logging(const std::string& component, const std::string& level,
                   const std::optional<RotatingFile>& file) {
  const spdlog::level::level_enum threshold = spdlog::level::from_str(level);
  // from_str answers `off` for a name it does not know.
  if (threshold == spdlog::level::off && level != "off") throw std::invalid_argument("unknown log level " + level);
  spdlog::sink_ptr sink;
  if (file) {
    if (file->max_files < 1) throw std::invalid_argument("a rotating log keeps at least one file");
    // spdlog's max_files counts the older files alone.
    sink = std::make_shared<spdlog::sinks::rotating_file_sink_mt>(file->path.string(), file->max_bytes,
                                                                 file->max_files - 1);
  } else {
    sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  }
  auto logger = std::make_shared<spdlog::logger>(component, std::move(sink));
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%eZ %l %n: %v", spdlog::pattern_time_type::utc);
  logger->set_level(threshold);
  logger->flush_on(spdlog::level::trace);
  spdlog::set_default_logger(std::move(logger));
  set_up = true;
}

bool logging_is_set_up() { return set_up; }

}  // namespace pipeflow::logging
