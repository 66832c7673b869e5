#pragma once
// The outcome of a server operation: Status when there is no value, Result<T> when there is one.
// The codes are the gRPC codes the server will answer with, so that mapping them is one switch.
#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace pipeflow::server {

enum class StatusCode {
  ok,
  invalid_argument,     // the request itself is malformed
  not_found,            // no job or sweep with that id
  failed_precondition,  // an illegal transition, or a database this build cannot use
  aborted,              // a stale attempt token: the job has moved on without this worker
  internal,             // SQLite failed; the message carries its error and the SQL
  cancelled,            // the caller went away mid-call
};

class [[nodiscard]] Status {
 public:
  Status() = default;  // ok
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  bool ok() const { return code_ == StatusCode::ok; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  const Status& status() const { return *this; }  // so that PIPEFLOW_RETURN_IF_ERROR takes both types

 private:
  StatusCode code_ = StatusCode::ok;
  std::string message_;
};

// A value or the Status (never ok) that explains why there is none.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_or_error_(std::move(value)) {}
  Result(Status error) : value_or_error_(std::move(error)) { assert(!std::get<Status>(value_or_error_).ok()); }

  bool ok() const { return std::holds_alternative<T>(value_or_error_); }
  Status status() const { return ok() ? Status() : std::get<Status>(value_or_error_); }

  const T& value() const& { return std::get<T>(value_or_error_); }
  T& value() & { return std::get<T>(value_or_error_); }
  T&& value() && { return std::get<T>(std::move(value_or_error_)); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, Status> value_or_error_;
};

}  // namespace pipeflow::server

// Early returns for code that chains fallible calls (the Arrow and Abseil idiom).
#define PIPEFLOW_RETURN_IF_ERROR(expr)                                                            \
  do {                                                                                            \
    if (auto pipeflow_status_ = (expr).status(); !pipeflow_status_.ok()) return pipeflow_status_; \
  } while (false)

#define PIPEFLOW_CONCAT_INNER(a, b) a##b
#define PIPEFLOW_CONCAT(a, b) PIPEFLOW_CONCAT_INNER(a, b)
#define PIPEFLOW_ASSIGN_OR_RETURN(lhs, expr) \
  PIPEFLOW_ASSIGN_OR_RETURN_IMPL(PIPEFLOW_CONCAT(pipeflow_result_, __LINE__), lhs, expr)
#define PIPEFLOW_ASSIGN_OR_RETURN_IMPL(result, lhs, expr) \
  auto result = (expr);                                   \
  if (!result.ok()) return result.status();               \
  lhs = std::move(result).value()
