// Compile-time or run-time sizes, in Eigen's convention.
#pragma once

#include "qrecover/error.hpp"

#include <fmt/format.h>
#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <type_traits>
#include <vector>

namespace qrecover {

/// Marks a size known only at run time (same value as Eigen::Dynamic).
inline constexpr int Dynamic = Eigen::Dynamic;

/// N values of T: a std::array when N is known at compile time (no heap), a std::vector when it
/// is Dynamic.
template <class T, int N>
using SizedStorage =
    std::conditional_t<N == Dynamic, std::vector<T>, std::array<T, static_cast<std::size_t>(N)>>;

/// Refuses a run-time count below 1, or one that contradicts the compile-time one (`name` names
/// the field).
template <int N>
void require_count(const char* name, std::size_t count) {
  require_parameter(count >= 1, name, count, "must be >= 1");
  if constexpr (N != Dynamic) {
    require_parameter(count == static_cast<std::size_t>(N), name, count,
                      fmt::format("must equal the compile-time count {}", N));
  }
}

}  // namespace qrecover
