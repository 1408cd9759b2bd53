// Errors thrown by qrecover. Every message names the offending parameter or input and its value.
#pragma once

#include <fmt/format.h>

#include <stdexcept>
#include <string>
#include <string_view>

namespace qrecover {

/// Base of every exception qrecover throws on purpose.
class Error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// A parameter struct held a value outside its documented range.
class InvalidParameter : public Error {
public:
  using Error::Error;
};

/// Run-time input (a pose, a reward, an angle) was unusable, e.g. not finite.
class InvalidInput : public Error {
public:
  using Error::Error;
};

// For validate() members, qrecover's and a user's own components alike.

/// Throws InvalidParameter: "invalid parameter <name> = <value>: <rule>".
template <class Value>
[[noreturn]] void throw_invalid_parameter(std::string_view name, const Value& value,
                                          std::string_view rule) {
  throw InvalidParameter(fmt::format("invalid parameter {} = {}: {}", name, value, rule));
}

/// Throws InvalidParameter naming `name` and `value` unless `ok`.
template <class Value>
void require_parameter(bool ok, std::string_view name, const Value& value, std::string_view rule) {
  if (!ok) {
    throw_invalid_parameter(name, value, rule);
  }
}

/// Throws InvalidInput: "invalid input <what> = <value>: <rule>". `value` by value: a reference
/// would make every hot-path caller spill it to the stack.
template <class Value>
[[noreturn]] void throw_invalid_input(std::string_view what, Value value, std::string_view rule) {
  throw InvalidInput(fmt::format("invalid input {} = {}: {}", what, value, rule));
}

}  // namespace qrecover
