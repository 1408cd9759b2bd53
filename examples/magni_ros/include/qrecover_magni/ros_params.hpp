// Reading private parameters with clear errors: a parameter that is set but has the wrong type
// or an out-of-range value stops the node with a message naming it and its value, instead of
// falling back to the default in silence.
#pragma once

#include <qrecover/config/learner_config.hpp>
#include <qrecover/error.hpp>

#include <ros/node_handle.h>

#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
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
  return "a whole number";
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

inline std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  return first == std::string::npos ? std::string()
                                    : s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

/// "[5, -5]" as numbers: `_name:=[5,-5]` on the command line arrives as a string, and so does a
/// launch file's <param value="[5,-5]">.
inline bool parse_number_list(const std::string& text, std::vector<double>& out) {
  const std::string t = trim(text);
  if (t.size() < 2 || t.front() != '[' || t.back() != ']') {
    return false;
  }
  out.clear();
  const std::string inner = trim(t.substr(1, t.size() - 2));
  if (inner.empty()) {
    return true;
  }
  std::istringstream items(inner);
  for (std::string item; std::getline(items, item, ',');) {
    item = trim(item);
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size()) {
      return false;
    }
    out.push_back(v);
  }
  return true;
}

// The parameter server's value as T, strictly: roscpp's own getParam rounds 2.5 to an integer
// 3 and never reads a list from a string, so the conversion is done here, once.
inline bool convert(XmlRpc::XmlRpcValue& v, double& out) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) {
    out = static_cast<double>(v);
    return true;
  }
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) {
    out = static_cast<int>(v);
    return true;
  }
  return false;
}
inline bool convert(XmlRpc::XmlRpcValue& v, int& out) {
  if (v.getType() != XmlRpc::XmlRpcValue::TypeInt) {
    return false;
  }
  out = static_cast<int>(v);
  return true;
}
inline bool convert(XmlRpc::XmlRpcValue& v, bool& out) {
  if (v.getType() != XmlRpc::XmlRpcValue::TypeBoolean) {
    return false;
  }
  out = static_cast<bool>(v);
  return true;
}
inline bool convert(XmlRpc::XmlRpcValue& v, std::string& out) {
  if (v.getType() != XmlRpc::XmlRpcValue::TypeString) {
    return false;
  }
  out = static_cast<std::string>(v);
  return true;
}
inline bool convert(XmlRpc::XmlRpcValue& v, std::vector<double>& out) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeString) {
    return parse_number_list(static_cast<std::string>(v), out);
  }
  if (v.getType() != XmlRpc::XmlRpcValue::TypeArray) {
    return false;
  }
  out.assign(static_cast<std::size_t>(v.size()), 0.0);
  for (int i = 0; i < v.size(); ++i) {
    if (!convert(v[i], out[static_cast<std::size_t>(i)])) {
      return false;
    }
  }
  return true;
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
  XmlRpc::XmlRpcValue raw;
  T value{};
  if (!nh.getParam(name, raw) || !detail::convert(raw, value)) {
    std::string rule = std::string("must be ") + detail::type_name<T>();
    if constexpr (std::is_same_v<T, std::vector<double>>) {
      rule += fmt::format(
          " such as [-5, 5] (command line: _{0}:='[-5, 5]'; roslaunch: {0}:='[-5, 5]')", name);
    }
    throw_bad_param(nh, name, detail::describe(nh, name), rule);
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

/// One of a kind's names (qrecover/config/kinds.hpp), as the command line spells them.
template <class Kind>
Kind kind_param(const ros::NodeHandle& nh, const std::string& name, Kind fallback) {
  return *parse_kind<Kind>(choice_param(nh, name, kind_name(fallback), kind_names<Kind>()));
}

/// A learner field (qrecover/config/learner_fields.hpp) from its parameter, `fallback` when it
/// is not set: a number or count within the field's bounds, a kind by name, a list by the
/// field's rule. The bounds are the table's, as validate() and qrecover-sim read them.
template <class F, class T>
T field_param(const ros::NodeHandle& nh, const F& f, const T& fallback) {
  const std::string name = f.name.param;
  if constexpr (std::is_same_v<T, double>) {
    const double v = param_or<double>(nh, name, fallback);
    if (!f.bounds.contains(v)) {
      throw_bad_param(nh, name, fmt::format("{}", v), "must be within " + f.bounds.text());
    }
    return v;
  } else if constexpr (std::is_same_v<T, std::size_t>) {
    return count_param(nh, name, fallback, static_cast<std::size_t>(f.bounds.lo),
                       static_cast<std::size_t>(f.bounds.hi));
  } else if constexpr (std::is_same_v<T, bool>) {
    return param_or<bool>(nh, name, fallback);
  } else if constexpr (std::is_enum_v<T>) {
    return kind_param(nh, name, fallback);
  } else {
    T v = param_or<T>(nh, name, fallback);
    if (const std::optional<ListProblem> p = find_list_problem(v, f.bounds, f.order)) {
      throw_bad_param(
          nh, name, detail::describe(nh, name),
          v.empty() ? p->rule : fmt::format("item {} ({}) {}", p->index + 1, v[p->index], p->rule));
    }
    return v;
  }
}

}  // namespace qrecover::magni
