// FailsWith: a GoogleTest predicate for errors. It holds when a Status (or a Result's error) has
// the expected code and its message contains the expected text, and else says what came instead.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "fdm/common/result.h"
#include "fdm/common/status.h"

namespace fdm::test_support {

inline ::testing::AssertionResult FailsWith(const Status& s, StatusCode code,
                                            const std::string& text) {
  if (s.code() == code && s.message().find(text) != std::string::npos) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "expected " << StatusCodeName(code) << " with '" << text << "', got "
         << StatusCodeName(s.code()) << ": " << s.message();
}

template <typename T>
::testing::AssertionResult FailsWith(const Result<T>& r, StatusCode code, const std::string& text) {
  if (r.has_value()) {
    return ::testing::AssertionFailure()
           << "expected " << StatusCodeName(code) << " with '" << text << "', got a value";
  }
  return FailsWith(r.error(), code, text);
}

}  // namespace fdm::test_support
