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

namespace fdm::result_internal {
inline const Status& StatusOf(const Status& s) { return s; }
template <typename T>
const Status& StatusOf(const Result<T>& r) {
  return r.error();
}
}  // namespace fdm::result_internal

// Evaluates a Status or Result expression and returns its Status from the enclosing function if
// it failed.
#define FDM_RETURN_IF_ERROR(expr)                             \
  do {                                                        \
    const auto& fdm_checked_ = (expr);                        \
    if (!::fdm::result_internal::StatusOf(fdm_checked_).ok()) \
      return ::fdm::result_internal::StatusOf(fdm_checked_);  \
  } while (false)

// Evaluates a Result<T> expression; on failure returns its Status from the enclosing function,
// otherwise moves the value into `lhs`, which may declare a variable:
//   FDM_ASSIGN_OR_RETURN(Mesh mesh, LoadMesh(path));
//   FDM_ASSIGN_OR_RETURN(existing, db.Find(id));
#define FDM_ASSIGN_OR_RETURN(lhs, expr) \
  FDM_ASSIGN_OR_RETURN_IMPL_(FDM_RESULT_CONCAT_(fdm_result_, __LINE__), lhs, expr)
#define FDM_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                               \
  if (!tmp.has_value()) return tmp.error();        \
  lhs = std::move(*tmp)
#define FDM_RESULT_CONCAT_(a, b) FDM_RESULT_CONCAT_INNER_(a, b)
#define FDM_RESULT_CONCAT_INNER_(a, b) a##b
