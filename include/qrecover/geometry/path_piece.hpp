// The pieces routes are made of: a straight segment or a circular arc, one type (no virtual
// call): a start pose, a length and a signed curvature (0: a segment; > 0: the arc turns left).
// A piece projects a pose to its closest point with the sign convention of path.hpp.
#pragma once

#include "qrecover/error.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/geometry/arc.hpp"
#include "qrecover/geometry/path.hpp"
#include "qrecover/geometry/pose.hpp"

#include <fmt/format.h>

#include <cmath>

namespace qrecover {

/// The closest point of a piece (or of a part of it) to a pose, and the squared distance to it.
struct PieceProjection {
  PathError error;           ///< progress: along the piece, from its start
  double distance_sq = 0.0;  ///< m^2
};

class PathPiece {
public:
  /// The segment from `from` to `to` (distinct, finite points).
  static PathPiece segment(Point2D from, Point2D to) {
    require_parameter(is_finite(from) && is_finite(to), "PathPiece.segment",
                      fmt::format("({}, {}) -> ({}, {})", from.x, from.y, to.x, to.y),
                      "the points must be finite");
    const double length = std::hypot(to.x - from.x, to.y - from.y);
    require_parameter(length > 0.0, "PathPiece.segment",
                      fmt::format("({}, {}) -> ({}, {})", from.x, from.y, to.x, to.y),
                      "the points must differ");
    return {{from.x, from.y, std::atan2(to.y - from.y, to.x - from.x)}, length, 0.0};
  }
  /// The arc that leaves `start` along its yaw, of `radius` (m, > 0), turning `sweep` (rad,
  /// > 0: left, counter-clockwise; |sweep| <= 2 pi).
  static PathPiece arc(const Pose2D& start, double radius, double sweep) {
    require_parameter(is_finite(start), "PathPiece.arc.start",
                      fmt::format("({}, {}, {})", start.x, start.y, start.yaw), "must be finite");
    require_parameter(std::isfinite(radius) && radius > 0.0, "PathPiece.arc.radius", radius,
                      "must be finite and > 0");
    require_parameter(std::isfinite(sweep) && sweep != 0.0 && std::fabs(sweep) <= two_pi,
                      "PathPiece.arc.sweep", sweep, "must be non-zero, within +-2 pi");
    const double curvature = sweep > 0.0 ? 1.0 / radius : -1.0 / radius;
    return {start, std::fabs(sweep) * radius, curvature};
  }

  double length() const noexcept { return length_; }
  double curvature() const noexcept { return curvature_; }
  bool is_arc() const noexcept { return curvature_ != 0.0; }
  /// Signed turn from start to end (rad), 0 for a segment.
  double sweep() const noexcept { return curvature_ * length_; }
  /// The point and direction `s` metres along the piece (the exact arc of arc.hpp).
  Pose2D pose_at(double s) const noexcept {
    Pose2D pose = start_;
    integrate_arc(pose, s, curvature_ * s, 1.0);
    return pose;
  }
  Pose2D start() const noexcept { return start_; }
  Pose2D end() const noexcept { return pose_at(length_); }
  /// An arc's centre (a segment has none: its start).
  Point2D centre() const noexcept { return centre_; }

  /// The closest point of the whole piece (the Path concept; progress in [0, length()]).
  PathError project(const Pose2D& pose) const noexcept {
    return closest(pose, 0.0, length_, false, false).error;
  }

  /// The closest point of the part [from, to] (0 <= from <= to <= length()). With
  /// `extend_before` / `extend_after` the piece continues straight along its tangent before
  /// `from` / after `to` (an open route's ends), where progress leaves [from, to].
  PieceProjection closest(const Pose2D& pose, double from, double to, bool extend_before,
                          bool extend_after) const noexcept {
    if (!is_arc()) {
      const double dx = pose.x - start_.x;
      const double dy = pose.y - start_.y;
      // The same formulas as StraightLine, so a route's segment reports the line's figures.
      const double along = dx * dir_x_ + dy * dir_y_;
      if ((along >= from || extend_before) && (along <= to || extend_after)) {
        const double lateral = dy * dir_x_ - dx * dir_y_;
        return {{lateral, wrap_angle(pose.yaw - start_.yaw), start_.yaw, along, 0.0},
                lateral * lateral};
      }
      return at_end(pose, along < from ? from : to, 0);
    }
    const double dx = pose.x - centre_.x;
    const double dy = pose.y - centre_.y;
    const double sign = curvature_ > 0.0 ? 1.0 : -1.0;
    const double radius = sign / curvature_;
    // The angle turned from the point at `from` to the pose's direction from the centre, in
    // the direction of travel, in [0, 2 pi).
    double turned = sign * (std::atan2(dy, dx) - start_angle_) - from / radius;
    turned -= two_pi * std::floor(turned / two_pi);
    const double span = (to - from) / radius;
    if (turned <= span) {
      const double s = from + turned * radius;
      const double gap = radius - std::hypot(dx, dy);  // > 0: inside the circle
      const double heading = wrap_angle(start_.yaw + curvature_ * s);
      return {{sign * gap, wrap_angle(pose.yaw - heading), heading, s, curvature_}, gap * gap};
    }
    // Outside the part: the nearer end is the one fewer radians away.
    if (turned - span <= two_pi - turned) {
      return at_end(pose, to, extend_after ? 1 : 0);
    }
    return at_end(pose, from, extend_before ? -1 : 0);
  }

private:
  PathPiece(const Pose2D& start, double length, double curvature)
      : start_{start.x, start.y, wrap_angle(start.yaw)}, length_(length), curvature_(curvature) {
    dir_x_ = std::cos(start_.yaw);
    dir_y_ = std::sin(start_.yaw);
    if (curvature_ != 0.0) {
      centre_ = {start_.x - dir_y_ / curvature_, start_.y + dir_x_ / curvature_};
      start_angle_ = std::atan2(start_.y - centre_.y, start_.x - centre_.x);
    } else {
      centre_ = {start_.x, start_.y};
    }
  }

  /// The pose against the point `s` along the piece. `extend` -1 / +1: the tangent line
  /// continues before / after it (curvature 0 there) and takes a pose lying that way.
  PieceProjection at_end(const Pose2D& pose, double s, int extend) const noexcept {
    const Pose2D q = pose_at(s);
    const double tx = std::cos(q.yaw);
    const double ty = std::sin(q.yaw);
    const double dx = pose.x - q.x;
    const double dy = pose.y - q.y;
    const double along = dx * tx + dy * ty;
    const double lateral = dy * tx - dx * ty;
    const double heading_error = wrap_angle(pose.yaw - q.yaw);
    if (extend != 0 && along * extend > 0.0) {
      return {{lateral, heading_error, q.yaw, s + along, 0.0}, lateral * lateral};
    }
    const double distance_sq = dx * dx + dy * dy;
    const double distance = std::sqrt(distance_sq);
    return {{lateral >= 0.0 ? distance : -distance, heading_error, q.yaw, s, curvature_},
            distance_sq};
  }

  Pose2D start_{};
  double length_ = 0.0;
  double curvature_ = 0.0;
  double dir_x_ = 1.0;
  double dir_y_ = 0.0;
  Point2D centre_{};
  double start_angle_ = 0.0;
};

}  // namespace qrecover
