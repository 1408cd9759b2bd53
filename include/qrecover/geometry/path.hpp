// Paths the robot is told to drive, and where a pose lies relative to them.
//
// Sign convention (used everywhere in qrecover):
//   cross_track   > 0  the robot is to the LEFT of the path (the path lies to its right);
//   heading_error > 0  the robot points counter-clockwise from the path direction;
//   progress           arc length along the path of the closest point (m), < 0 before the start.
//   curvature     > 0  the path turns left (counter-clockwise) at the closest point, 1/m; 0 on a
//                      straight part.
//
// Any type with these project() and length() is a path (the concept qrecover::Path). Arcs and
// routes of segments and arcs: path_piece.hpp, route.hpp.
#pragma once

#include "qrecover/error.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/geometry/pose.hpp"

#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

namespace qrecover {

/// Where a pose lies relative to a path (see the sign convention above).
struct PathError {
  double cross_track = 0.0;    ///< m, > 0: robot left of the path
  double heading_error = 0.0;  ///< rad in [-pi, pi), > 0: robot turned counter-clockwise
  double path_heading = 0.0;   ///< rad in [-pi, pi), direction of the path at the closest point
  double progress = 0.0;       ///< m along the path
  double curvature = 0.0;      ///< 1/m at the closest point, > 0: the path turns left
};

/// An infinite straight line through `origin` pointing along `heading` (the seed's path).
class StraightLine {
public:
  StraightLine() = default;
  StraightLine(Point2D origin, double heading) : origin_(origin), heading_(wrap_angle(heading)) {
    require_parameter(is_finite(origin), "StraightLine.origin.x/y",
                      fmt::format("({}, {})", origin.x, origin.y), "must be finite");
    require_parameter(std::isfinite(heading), "StraightLine.heading", heading, "must be finite");
    dir_x_ = std::cos(heading_);
    dir_y_ = std::sin(heading_);
  }
  /// The line a robot would drive from `start` if it kept its heading.
  static StraightLine from_pose(const Pose2D& start) { return {{start.x, start.y}, start.yaw}; }

  PathError project(const Pose2D& pose) const noexcept {
    const double dx = pose.x - origin_.x;
    const double dy = pose.y - origin_.y;
    PathError e;
    e.progress = dx * dir_x_ + dy * dir_y_;
    e.cross_track = dy * dir_x_ - dx * dir_y_;
    e.path_heading = heading_;
    e.heading_error = wrap_angle(pose.yaw - heading_);
    e.curvature = 0.0;
    return e;
  }
  static constexpr double length() noexcept { return std::numeric_limits<double>::infinity(); }
  Point2D origin() const noexcept { return origin_; }
  double heading() const noexcept { return heading_; }
  /// The point of the line `progress` metres from its origin.
  Point2D point_at(double progress) const noexcept {
    return {origin_.x + progress * dir_x_, origin_.y + progress * dir_y_};
  }

private:
  Point2D origin_{};
  double heading_ = 0.0;
  double dir_x_ = 1.0;
  double dir_y_ = 0.0;
};

/// A path through waypoints joined by straight segments. Before the first and after the last
/// waypoint the end segments extend, so progress may be < 0 or > length().
class Polyline {
public:
  explicit Polyline(std::vector<Point2D> waypoints) : points_(std::move(waypoints)) {
    require_parameter(points_.size() >= 2, "Polyline.waypoints.size()", points_.size(),
                      "needs at least 2 waypoints");
    segments_.reserve(points_.size() - 1);
    double arc = 0.0;
    for (std::size_t i = 0; i < points_.size(); ++i) {
      require_parameter(is_finite(points_[i]), fmt::format("Polyline.waypoints[{}]", i),
                        fmt::format("({}, {})", points_[i].x, points_[i].y), "must be finite");
      if (i == 0) {
        continue;
      }
      const double dx = points_[i].x - points_[i - 1].x;
      const double dy = points_[i].y - points_[i - 1].y;
      const double len = std::hypot(dx, dy);
      require_parameter(len > 0.0, fmt::format("Polyline.waypoints[{}]", i),
                        fmt::format("({}, {})", points_[i].x, points_[i].y),
                        "repeats the previous waypoint");
      segments_.push_back({dx / len, dy / len, wrap_angle(std::atan2(dy, dx)), len, arc});
      arc += len;
    }
    length_ = arc;
  }

  PathError project(const Pose2D& pose) const noexcept {
    double best_distance_sq = std::numeric_limits<double>::infinity();
    PathError best;
    const std::size_t last = segments_.size() - 1;
    for (std::size_t i = 0; i < segments_.size(); ++i) {
      const Segment& s = segments_[i];
      const double dx = pose.x - points_[i].x;
      const double dy = pose.y - points_[i].y;
      double along = dx * s.dir_x + dy * s.dir_y;
      const double lateral = dy * s.dir_x - dx * s.dir_y;
      // Only the end segments extend beyond their waypoints.
      if (along < 0.0 && i != 0) {
        along = 0.0;
      } else if (along > s.length && i != last) {
        along = s.length;
      }
      const double ax = dx - along * s.dir_x;
      const double ay = dy - along * s.dir_y;
      const double distance_sq = ax * ax + ay * ay;
      if (distance_sq < best_distance_sq) {
        best_distance_sq = distance_sq;
        const double distance = std::sqrt(distance_sq);
        best.cross_track = lateral >= 0.0 ? distance : -distance;
        best.path_heading = s.heading;
        best.heading_error = wrap_angle(pose.yaw - s.heading);
        best.progress = s.start_arc + along;
        best.curvature = 0.0;  // a polyline is straight between its corners
      }
    }
    return best;
  }
  double length() const noexcept { return length_; }
  const std::vector<Point2D>& waypoints() const noexcept { return points_; }

private:
  struct Segment {
    double dir_x, dir_y, heading, length, start_arc;
  };
  std::vector<Point2D> points_;
  std::vector<Segment> segments_;
  double length_ = 0.0;
};

}  // namespace qrecover
