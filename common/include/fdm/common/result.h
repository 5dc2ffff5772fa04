// fdm::Result<T>: a value or the Status that explains why there is none.
// Its interface follows C++23 std::expected (has_value, value, error, operator*, ->), so moving
// to std::expected later is a rename.
//
// Thread-safety: a value type; the usual rules for T apply.
#pragma once

#include <cassert>
#include <optional>
#include <utility>

#include "fdm/common/status.h"

namespace fdm {

template <typename T>
class [[nodiscard]] Result {
 public:
  // A Result holding a value.
  Result(T value) : value_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  // A failed Result. REQUIRES: !status.ok().
  Result(Status status) : status_(std::move(status)) {  // NOLINT(google-explicit-constructor)
    assert(!status_.ok() && "a failed Result needs a non-ok Status");
  }

  bool has_value() const { return value_.has_value(); }
  explicit operator bool() const { return has_value(); }

  // REQUIRES: has_value().
  T& value() & {
    assert(has_value());
    return *value_;
  }
  const T& value() const& {
    assert(has_value());
    return *value_;
  }
  T&& value() && {
    assert(has_value());
    return std::move(*value_);
  }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  // The failure; Status::Ok() when a value is held.
  const Status& error() const { return status_; }
  Status status() const { return status_; }

 private:
  std::optional<T> value_;
  Status status_;
};

}  // namespace fdm

// Evaluates a Status expression and returns it from the enclosing function if it failed.
#define FDM_RETURN_IF_ERROR(expr)              \
  do {                                         \
    ::fdm::Status fdm_status_ = (expr);        \
    if (!fdm_status_.ok()) return fdm_status_; \
  } while (false)
