// Helpers to assert on qrecover's error messages.
#pragma once

#include <qrecover/error.hpp>

#include <string>

namespace qrecover_test {

/// The message of the `Exception` that `f()` throws, or a marker that no such exception came.
template <class Exception, class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const Exception& e) {
    return e.what();
  }
  return "<nothing of the expected type was thrown>";
}

}  // namespace qrecover_test
