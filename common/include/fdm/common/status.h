// fdm::Status: the outcome of an operation that can fail for routine reasons
// (bad input, a busy database, a lost link). No exceptions cross library APIs;
// a fallible call returns Status or Result<T> and says why it failed.
//
// Thread-safety: a Status is a value; const methods are safe to share.
#pragma once

#include <string>
#include <string_view>
#include <utility>

namespace fdm {

// What kind of failure a Status reports. Callers branch on the code, humans read the message.
enum class StatusCode {
  kOk = 0,
  kInvalidArgument,     // a parameter or option is impossible (negative thickness, unknown unit)
  kNotFound,            // a file, profile or record does not exist
  kDataError,           // input data is malformed (a broken STL, garbage on the wire)
  kIoError,             // the operating system refused a read, write or open
  kFailedPrecondition,  // the operation does not apply in the current state
  kOutOfRange,          // a value lies outside a valid range (the range is in the message)
  kUnavailable,         // a resource is busy or gone for now; trying again may help
  kInternal,            // a bug: an invariant did not hold
  kCancelled,           // the caller asked the operation to stop, and it stopped
};

// Returns a short stable name of the code ("data error").
std::string_view StatusCodeName(StatusCode code);

// The result of an operation: ok, or a code with a message that names the problem.
class [[nodiscard]] Status {
 public:
  Status() = default;  // ok
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  static Status InvalidArgument(std::string m) {
    return {StatusCode::kInvalidArgument, std::move(m)};
  }
  static Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
  static Status DataError(std::string m) { return {StatusCode::kDataError, std::move(m)}; }
  static Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
  static Status FailedPrecondition(std::string m) {
    return {StatusCode::kFailedPrecondition, std::move(m)};
  }
  static Status OutOfRange(std::string m) { return {StatusCode::kOutOfRange, std::move(m)}; }
  static Status Unavailable(std::string m) { return {StatusCode::kUnavailable, std::move(m)}; }
  static Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }
  static Status Cancelled(std::string m) { return {StatusCode::kCancelled, std::move(m)}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  // Returns a copy whose message is "context: message" (for adding a file name or a step).
  Status WithContext(std::string_view context) const;

  // "ok", or "<code name>: <message>".
  std::string ToString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

}  // namespace fdm
