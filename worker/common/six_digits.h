#pragma once
// A computed value in a message, to six significant digits: as a person writes it, free of rounding
// noise.
#include <cstdio>
#include <string>

namespace pipeflow {

inline std::string six_digits(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

}  // namespace pipeflow
