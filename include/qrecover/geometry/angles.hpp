// Angle helpers. qrecover works in radians; degrees appear only at the edges (parameters, CLI).
#pragma once

#include <cmath>

namespace qrecover {

inline constexpr double pi = 3.14159265358979323846;
inline constexpr double two_pi = 2.0 * pi;

constexpr double deg_to_rad(double degrees) noexcept { return degrees * (pi / 180.0); }
constexpr double rad_to_deg(double radians) noexcept { return radians * (180.0 / pi); }

/// Wraps an angle into [-pi, pi). Non-finite input stays non-finite.
inline double wrap_angle(double radians) noexcept {
  if (radians >= -pi && radians < pi) {
    return radians;
  }
  // std::remainder is exact, so the result lies in [-pi, pi] for any finite input; the
  // floor-based formula could round to just outside the range near odd multiples of pi.
  const double wrapped = std::remainder(radians, two_pi);
  return wrapped >= pi ? -pi : wrapped;
}

}  // namespace qrecover
