// The Stanley-style combined angle of the seed report.
#pragma once

#include "qrecover/error.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/geometry/path.hpp"

#include <cmath>

namespace qrecover {

/// combined = atan2(-cross_track, lookahead) - heading_error, wrapped into [-pi, pi).
///
/// It points from the robot's heading to a point `lookahead` metres ahead on the path:
/// positive means the path lies to the left, so the robot should turn counter-clockwise.
struct CombinedAngle {
  double lookahead_m = 0.5;

  void validate() const {
    require_parameter(std::isfinite(lookahead_m) && lookahead_m > 0.0, "CombinedAngle.lookahead_m",
                      lookahead_m, "must be > 0");
  }

  double operator()(const PathError& error) const noexcept {
    return wrap_angle(std::atan2(-error.cross_track, lookahead_m) - error.heading_error);
  }
};

}  // namespace qrecover
