#pragma once
// A time left as the programs show it (pipeflow-worker run's progress bar, pipeflow watch): H:MM:SS.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace pipeflow {

// "0:04:05" for 245 s; hours go past 24 ("76:00:59"); never negative.
inline std::string clock_time(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char text[32];
  std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  return text;
}

}  // namespace pipeflow
