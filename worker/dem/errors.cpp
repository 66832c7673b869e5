#include "dem/errors.h"

#include <cstdio>

namespace pipeflow::dem {

namespace {
std::string describe(double time, long body, const std::string& reason) {
  char head[96];
  std::snprintf(head, sizeof head, "numerically unstable at t = %.9g s, body %ld: ", time, body);
  return head + reason;
}
}  // namespace

InstabilityError::InstabilityError(double time, long body, const std::string& reason)
    : std::runtime_error(describe(time, body, reason)), time_(time), body_(body) {}

}  // namespace pipeflow::dem
