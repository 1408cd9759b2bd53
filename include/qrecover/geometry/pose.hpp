// Planar points and poses.
#pragma once

#include <cmath>

namespace qrecover {

struct Point2D {
  double x = 0.0;  ///< m
  double y = 0.0;  ///< m
};

/// A planar pose: position in metres, yaw in radians, counter-clockwise from +x.
struct Pose2D {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

inline bool is_finite(const Point2D& p) noexcept {
  return std::isfinite(p.x) && std::isfinite(p.y);
}
inline bool is_finite(const Pose2D& p) noexcept {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw);
}

}  // namespace qrecover
