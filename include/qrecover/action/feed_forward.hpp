// The path's feed-forward: on a path that curves, driving it needs the turn rate v * curvature
// before any correction. Learned and tuned turn rates are corrections on top of it, so a table
// learned on a line means the same on an arc (the trainer's commands and the simulator's PI
// baseline add it here).
#pragma once

#include "qrecover/action/velocity_command.hpp"
#include "qrecover/geometry/path.hpp"

#include <cmath>

namespace qrecover {

/// `command` with the turn rate a path of `curvature` (1/m, > 0 turns left) needs at its speed
/// added. A straight path (curvature exactly 0) leaves the command untouched, bit for bit.
constexpr VelocityCommand with_feed_forward(const VelocityCommand& command,
                                            double curvature) noexcept {
  if (curvature == 0.0) {
    return command;
  }
  return {command.linear, command.angular + command.linear * curvature};
}

/// The curvature to feed forward a command that acts from `pose` (`at`: its projection on
/// `path`) over the next `distance_m` of the path: the mean of the path's curvature at the
/// closest point and `distance_m` further along (the trapezoid rule over one command). A command
/// that acts across an arc's start or end then turns half the arc's rate, not all or none of it:
/// at 0.35 m/s a 0.5 m arc's 0.7 rad/s held for one 0.2 s period too early or too late leaves
/// 8 deg of heading error. Exactly 0 where both points are straight.
template <class PathT>
double feed_forward_curvature(const PathT& path, const Pose2D& pose, const PathError& at,
                              double distance_m) noexcept {
  const double c = std::cos(at.path_heading);
  const double s = std::sin(at.path_heading);
  // The closest point, then distance_m along the path's direction there.
  const Pose2D ahead{pose.x + at.cross_track * s + distance_m * c,
                     pose.y - at.cross_track * c + distance_m * s, at.path_heading};
  const double end = path.project(ahead).curvature;
  if (at.curvature == 0.0 && end == 0.0) {
    return 0.0;
  }
  return 0.5 * (at.curvature + end);
}

}  // namespace qrecover
