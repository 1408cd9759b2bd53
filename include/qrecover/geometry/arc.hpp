// Exact motion of a planar pose under a constant body velocity (forward v, turn rate w).
#pragma once

#include "qrecover/geometry/angles.hpp"
#include "qrecover/geometry/pose.hpp"

#include <cmath>

namespace qrecover {

/// sin(x) / x. For |x| < 0.1 (every turn of the seed's actions in one period) a Taylor
/// polynomial: its first omitted term, x^10 / 11!, is below 3e-18, so it is exact to double
/// precision and saves a sin() call; beyond it, sin(x) / x.
inline double sinc(double x) noexcept {
  if (std::fabs(x) < 0.1) {
    const double x2 = x * x;
    return 1.0 +
           x2 * (-1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0 + x2 * (1.0 / 362880.0))));
  }
  return std::sin(x) / x;
}

/// Moves `pose` along the exact arc of a constant (v, w) held for `dt` seconds.
///
/// The displacement is the arc's chord: length v dt sinc(w dt / 2), pointing along the heading
/// at mid-interval. This form has no 1/w, so it loses nothing when the arc is (nearly) straight.
inline void integrate_arc(Pose2D& pose, double v, double w, double dt) noexcept {
  const double half_turn = 0.5 * w * dt;
  const double chord = v * dt * sinc(half_turn);
  const double mid_heading = pose.yaw + half_turn;
  pose.x += chord * std::cos(mid_heading);
  pose.y += chord * std::sin(mid_heading);
  pose.yaw = wrap_angle(pose.yaw + 2.0 * half_turn);
}

}  // namespace qrecover
