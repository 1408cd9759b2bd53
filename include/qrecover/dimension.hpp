// Compile-time or run-time sizes, in Eigen's convention.
#pragma once

#include <Eigen/Core>

namespace qrecover {

/// Marks a size known only at run time (same value as Eigen::Dynamic).
inline constexpr int Dynamic = Eigen::Dynamic;

}  // namespace qrecover
