#pragma once
// Errors the DEM core reports. Both carry a message meant for the user.
#include <cstdio>
#include <stdexcept>
#include <string>

namespace pipeflow::dem {

// A setup the core refuses before running (a bad scene): the message names the quantity, the value and
// what is allowed.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The run became numerically unstable: the message names the time, the body and the reason.
class InstabilityError : public std::runtime_error {
 public:
  InstabilityError(double time, long body, const std::string& reason);
  double time() const { return time_; }
  long body() const { return body_; }

 private:
  double time_;
  long body_;
};

// A message with printf-style numbers in it, e.g. format_message("%.4g s", dt).
template <class... Numbers>
std::string format_message(const char* fmt, Numbers... numbers) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, fmt, numbers...);
  return buffer;
}

}  // namespace pipeflow::dem
