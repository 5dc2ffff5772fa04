// ValueOrFail: unwraps a Result in a test helper. A failed Result fails the running test with the
// Status and the step that produced it, and leaves the test body by an exception that GoogleTest
// reports; the other tests of the binary still run (a helper never aborts the whole binary).
#pragma once

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <utility>

#include "fdm/common/result.h"

namespace fdm::test_support {

// Thrown out of a test helper whose step failed; GoogleTest catches it and fails the test.
class HelperFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

template <typename T>
T ValueOrFail(Result<T> result, const std::string& step) {
  if (!result.has_value()) {
    const std::string message = step + ": " + result.error().ToString();
    ADD_FAILURE() << message;
    throw HelperFailed(message);
  }
  return std::move(*result);
}

}  // namespace fdm::test_support
