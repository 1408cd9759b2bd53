// Reading private parameters with clear errors: a parameter that is set but has the wrong type
// or an out-of-range value stops the node with a message naming it and its value, instead of
// falling back to the default in silence.
#pragma once

#include <qrecover/error.hpp>

#include <ros/node_handle.h>

#include <cmath>
#include <cstddef>
#include <sstream>
#include <string>
#include <vector>

namespace qrecover::magni {

namespace detail {
template <class T>
const char* type_name();
template <>
inline const char* type_name<double>() {
  return "a number";
}
template <>
inline const char* type_name<int>() {
  return "an integer";
}
template <>
inline const char* type_name<bool>() {
  return "true or false";
}
template <>
inline const char* type_name<std::string>() {
  return "a string";
}
template <>
inline const char* type_name<std::vector<double>>() {
  return "a list of numbers";
}

inline std::string describe(const ros::NodeHandle& nh, const std::string& name) {
  XmlRpc::XmlRpcValue raw;
  if (!nh.getParam(name, raw)) {
    return "?";
  }
  std::ostringstream out;
  raw.write(out);
  return out.str();
}
}  // namespace detail

[[noreturn]] inline void throw_bad_param(const ros::NodeHandle& nh, const std::string& name,
                                         const std::string& value, const std::string& rule) {
  throw InvalidParameter(
      fmt::format("invalid parameter {} = {}: {}", nh.resolveName(name), value, rule));
}

/// The parameter's value, `fallback` when it is not set; throws when it is set to a wrong type.
template <class T>
T param_or(const ros::NodeHandle& nh, const std::string& name, const T& fallback) {
  if (!nh.hasParam(name)) {
    return fallback;
  }
  T value{};
  if (!nh.getParam(name, value)) {
    throw_bad_param(nh, name, detail::describe(nh, name),
                    std::string("must be ") + detail::type_name<T>());
  }
  return value;
}

/// A finite number within [lo, hi].
inline double number_param(const ros::NodeHandle& nh, const std::string& name, double fallback,
                           double lo, double hi) {
  const double v = param_or<double>(nh, name, fallback);
  if (!std::isfinite(v) || v < lo || v > hi) {
    throw_bad_param(nh, name, fmt::format("{}", v), fmt::format("must be within [{}, {}]", lo, hi));
  }
  return v;
}

/// A number > lo (exclusive) and <= hi.
inline double positive_param(const ros::NodeHandle& nh, const std::string& name, double fallback,
                             double hi = 1e9) {
  const double v = param_or<double>(nh, name, fallback);
  if (!std::isfinite(v) || v <= 0.0 || v > hi) {
    throw_bad_param(nh, name, fmt::format("{}", v), fmt::format("must be > 0 and <= {}", hi));
  }
  return v;
}

/// An integer within [lo, hi].
inline std::size_t count_param(const ros::NodeHandle& nh, const std::string& name,
                               std::size_t fallback, std::size_t lo, std::size_t hi) {
  const int v = param_or<int>(nh, name, static_cast<int>(fallback));
  if (v < 0 || static_cast<std::size_t>(v) < lo || static_cast<std::size_t>(v) > hi) {
    throw_bad_param(nh, name, fmt::format("{}", v), fmt::format("must be within [{}, {}]", lo, hi));
  }
  return static_cast<std::size_t>(v);
}

/// One of `choices`.
inline std::string choice_param(const ros::NodeHandle& nh, const std::string& name,
                                const std::string& fallback,
                                const std::vector<std::string>& choices) {
  const std::string v = param_or<std::string>(nh, name, fallback);
  for (const std::string& c : choices) {
    if (v == c) {
      return v;
    }
  }
  std::string known;
  for (const std::string& c : choices) {
    known += known.empty() ? c : " | " + c;
  }
  throw_bad_param(nh, name, v, "must be one of " + known);
}

}  // namespace qrecover::magni
