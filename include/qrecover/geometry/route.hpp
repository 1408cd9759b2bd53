// Routes: pieces (path_piece.hpp) driven one after the other, open or closed (a lap), built
// from waypoints whose corners are rounded by a tangent arc or left for a turn in place.
//
// Progress on a closed route wraps: it lies in [0, length()), 0 at the start. An open route's
// first and last pieces continue straight along their end tangents, so progress may be < 0 or
// > length() there. Route::project searches the whole route; where a route passes near itself
// (figure-eight's crossing) the closest point can belong to another part of the lap, so a robot
// that drives a route projects through a RouteTracker, which searches only within a window of
// progress around its previous answer.
#pragma once

#include "qrecover/error.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/geometry/path.hpp"
#include "qrecover/geometry/path_piece.hpp"
#include "qrecover/geometry/pose.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace qrecover {

/// A waypoint of a route and how its corner is driven: 0 turns in place, > 0 rounds the corner
/// with a tangent arc of that radius (m).
struct RouteWaypoint {
  Point2D point;
  double corner_radius_m = 0.0;
};

/// A corner the robot stops at and turns in place: from heading_in to heading_out.
struct RouteCorner {
  Point2D position;
  double heading_in = 0.0;   ///< rad, the path's direction arriving
  double heading_out = 0.0;  ///< rad, the path's direction leaving
  double progress = 0.0;     ///< m; a closed route's corner at its start: length()
};

/// What Route::from_waypoints does with a corner radius whose arc does not fit between the
/// neighbouring corners.
enum class CornerFit {
  refuse,  ///< an error naming the waypoint (a route file: the radius is the author's)
  shrink   ///< the largest radius that takes at most half of each neighbouring segment
};

/// A waypoint list was refused; index() names the waypoint (the route file maps it to a line).
class RouteWaypointError : public InvalidParameter {
public:
  RouteWaypointError(std::size_t index, const RouteWaypoint& w, std::string cause)
      : InvalidParameter(fmt::format("invalid parameter Route.waypoints[{}] = ({}, {}, {}): {}",
                                     index, w.point.x, w.point.y, w.corner_radius_m, cause)),
        index_(index),
        cause_(std::move(cause)) {}
  std::size_t index() const noexcept { return index_; }
  const std::string& cause() const noexcept { return cause_; }

private:
  std::size_t index_;
  std::string cause_;
};

class Route {
public:
  /// Consecutive points closer than this are refused as repeated (m).
  static constexpr double min_segment_m = 1e-3;

  /// Pieces end to end (each starts where the previous ends, within 1e-6 m; closed: the last
  /// ends at the first's start). Where the direction jumps is a turn-in-place corner.
  static Route from_pieces(std::vector<PathPiece> pieces, bool closed) {
    require_parameter(!pieces.empty(), "Route.pieces.size()", 0, "needs at least one piece");
    Route route;
    route.pieces_ = std::move(pieces);
    route.closed_ = closed;
    const std::size_t n = route.pieces_.size();
    route.starts_.reserve(n + 1);
    double progress = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      route.starts_.push_back(progress);
      progress += route.pieces_[i].length();
      if (i + 1 < n || closed) {
        route.join(i, (i + 1) % n, progress);
      }
    }
    route.starts_.push_back(progress);
    return route;
  }

  /// Waypoints joined by segments; closed when the last point equals the first. At an interior
  /// waypoint (every one, closed) whose direction changes the corner is rounded by a tangent
  /// arc of corner_radius_m, or turned in place when it is 0. Refused, naming the waypoint:
  /// fewer than 2 points, a point not finite, a repeat of the previous point, a radius < 0,
  /// on an open route's end, or one whose arc does not fit between its neighbouring corners.
  /// A closed route with a rounded first corner starts where that corner's arc ends.
  /// CornerFit::shrink rounds a corner whose arc does not fit with the largest radius that
  /// takes at most half of each neighbouring segment instead (a planner's dense path).
  static Route from_waypoints(const std::vector<RouteWaypoint>& waypoints,
                              CornerFit fit = CornerFit::refuse) {
    const std::size_t count = waypoints.size();
    for (std::size_t i = 0; i < count; ++i) {
      const RouteWaypoint& w = waypoints[i];
      if (!is_finite(w.point) || !std::isfinite(w.corner_radius_m)) {
        throw RouteWaypointError(i, w, "must be finite");
      }
      if (w.corner_radius_m < 0.0) {
        throw RouteWaypointError(i, w, "the corner radius must be >= 0");
      }
      if (i > 0 && distance(w.point, waypoints[i - 1].point) < min_segment_m) {
        throw RouteWaypointError(
            i, w, fmt::format("repeats the previous point (closer than {} m)", min_segment_m));
      }
    }
    if (count < 2) {
      throw InvalidParameter(fmt::format(
          "invalid parameter Route.waypoints.size() = {}: needs at least 2 points", count));
    }
    const bool closed = count > 2 && waypoints.front().point.x == waypoints.back().point.x &&
                        waypoints.front().point.y == waypoints.back().point.y;
    // Corners 0..k-1 at the distinct points; segment j runs from point j to point j + 1.
    const std::size_t k = closed ? count - 1 : count;
    const std::size_t segments = closed ? k : k - 1;
    const double closing_radius = waypoints.back().corner_radius_m;
    if (closed && closing_radius != 0.0 && closing_radius != waypoints.front().corner_radius_m) {
      throw RouteWaypointError(count - 1, waypoints.back(),
                               fmt::format("closes the route at the first point, whose corner "
                                           "radius is {}: give that, 0 or none",
                                           waypoints.front().corner_radius_m));
    }
    std::vector<double> heading(segments);
    std::vector<double> seg_length(segments);
    for (std::size_t j = 0; j < segments; ++j) {
      const Point2D a = waypoints[j].point;
      const Point2D b = waypoints[(j + 1) % k].point;
      heading[j] = std::atan2(b.y - a.y, b.x - a.x);
      seg_length[j] = distance(a, b);
    }
    // Each corner's turn and the length its arc takes from each neighbouring segment.
    std::vector<double> turn(k, 0.0);
    std::vector<double> cut(k, 0.0);
    std::vector<double> arc_radius(k, 0.0);
    for (std::size_t c = 0; c < k; ++c) {
      const bool interior = closed || (c > 0 && c + 1 < k);
      const double radius = waypoints[c].corner_radius_m;
      if (!interior) {
        if (radius != 0.0) {
          throw RouteWaypointError(c, waypoints[c], "an open route's end has no corner to round");
        }
        continue;
      }
      const std::size_t in = (c + segments - 1) % segments;
      const std::size_t out = c % segments;
      turn[c] = wrap_angle(heading[out] - heading[in]);
      if (radius > 0.0 && std::fabs(turn[c]) > corner_tolerance_rad) {
        const double half_turn_tan = std::tan(0.5 * std::fabs(turn[c]));
        cut[c] = radius * half_turn_tan;
        arc_radius[c] = radius;
        const double room = 0.5 * std::min(seg_length[in], seg_length[out]);
        if (fit == CornerFit::shrink && cut[c] > room) {
          cut[c] = room;
          arc_radius[c] = room / half_turn_tan;
        }
      }
    }
    for (std::size_t j = 0; j < segments; ++j) {
      const std::size_t a = j;
      const std::size_t b = (j + 1) % k;
      if (cut[a] + cut[b] > seg_length[j] * (1.0 + 1e-12)) {
        const std::size_t named = cut[b] > 0.0 ? b : a;
        throw RouteWaypointError(
            named, waypoints[named],
            fmt::format("the corner arcs need {:.6g} m of the {:.6g} m between points {} and {}: "
                        "the radius does not fit",
                        cut[a] + cut[b], seg_length[j], a, b));
      }
    }
    std::vector<PathPiece> pieces;
    pieces.reserve(2 * segments);
    for (std::size_t j = 0; j < segments; ++j) {
      const Point2D a = waypoints[j].point;
      const Point2D b = waypoints[(j + 1) % k].point;
      const double cx = (b.x - a.x) / seg_length[j];
      const double cy = (b.y - a.y) / seg_length[j];
      const Point2D from{a.x + cut[j] * cx, a.y + cut[j] * cy};
      const std::size_t next = (j + 1) % k;
      const Point2D to{b.x - cut[next] * cx, b.y - cut[next] * cy};
      if (seg_length[j] - cut[j] - cut[next] > 1e-9) {
        pieces.push_back(PathPiece::segment(from, to));
      }
      if (cut[next] > 0.0) {
        pieces.push_back(PathPiece::arc({to.x, to.y, heading[j]}, arc_radius[next], turn[next]));
      }
    }
    return from_pieces(std::move(pieces), closed);
  }

  /// The closest point of the whole route. Ties (a joint): the piece heading closest to the
  /// pose's yaw (a turn-in-place corner), then the piece driven next.
  PathError project(const Pose2D& pose) const noexcept {
    return finish(search(pose, 0.0, length(), !closed_, !closed_));
  }

  /// The closest point whose progress lies within `window_m` of `progress_hint`.
  PathError project_near(const Pose2D& pose, double progress_hint, double window_m) const noexcept {
    const double total = length();
    if (!closed_) {
      const double lo = progress_hint - window_m;
      const double hi = progress_hint + window_m;
      return finish(search(pose, std::clamp(lo, 0.0, total), std::clamp(hi, 0.0, total), lo <= 0.0,
                           hi >= total));
    }
    if (2.0 * window_m >= total) {
      return project(pose);
    }
    const double hint = wrap_progress(progress_hint);
    const double lo = hint - window_m;
    const double hi = hint + window_m;
    if (lo >= 0.0 && hi <= total) {
      return finish(search(pose, lo, hi, false, false));
    }
    // The window holds the seam: the end of the lap and its start.
    const PieceProjection end = search(pose, lo < 0.0 ? lo + total : lo, total, false, false);
    const PieceProjection start = search(pose, 0.0, hi > total ? hi - total : hi, false, false);
    return finish(closer(end, start) ? end : start);
  }

  double length() const noexcept { return starts_.back(); }
  bool closed() const noexcept { return closed_; }
  /// The pose at progress 0: where a lap starts.
  Pose2D start_pose() const noexcept { return pieces_.front().start(); }
  /// The point and direction at `progress` (wrapped on a closed route, clamped on an open one).
  Pose2D pose_at(double progress) const noexcept {
    const double p = closed_ ? wrap_progress(progress) : std::clamp(progress, 0.0, length());
    const std::size_t i = piece_at(p);
    return pieces_[i].pose_at(p - starts_[i]);
  }
  const std::vector<PathPiece>& pieces() const noexcept { return pieces_; }
  /// The turn-in-place corners in the order they are driven.
  const std::vector<RouteCorner>& corners() const noexcept { return corners_; }
  /// `progress` into [0, length()) (a closed route's lap).
  double wrap_progress(double progress) const noexcept {
    const double total = length();
    double p = progress - total * std::floor(progress / total);
    return p >= total ? 0.0 : p;
  }

private:
  static constexpr double joint_tolerance_m = 1e-6;
  static constexpr double corner_tolerance_rad = 1e-6;

  Route() = default;

  static double distance(Point2D a, Point2D b) noexcept { return std::hypot(b.x - a.x, b.y - a.y); }

  /// Checks that piece `next` starts where `i` ends; records a corner where the direction jumps.
  void join(std::size_t i, std::size_t next, double progress) {
    const Pose2D end = pieces_[i].end();
    const Pose2D start = pieces_[next].start();
    require_parameter(std::hypot(start.x - end.x, start.y - end.y) <= joint_tolerance_m,
                      fmt::format("Route.pieces[{}].start", next),
                      fmt::format("({}, {})", start.x, start.y),
                      fmt::format("must be where piece {} ends, ({}, {})", i, end.x, end.y));
    if (std::fabs(wrap_angle(start.yaw - end.yaw)) > corner_tolerance_rad) {
      corners_.push_back({{start.x, start.y}, end.yaw, start.yaw, progress});
    }
  }

  /// The piece holding `progress` in [0, length()].
  std::size_t piece_at(double progress) const noexcept {
    const auto it = std::upper_bound(starts_.begin(), starts_.end(), progress);
    const auto i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - starts_.begin() - 1, 0));
    return std::min(i, pieces_.size() - 1);
  }

  static bool closer(const PieceProjection& a, const PieceProjection& b) noexcept {
    const double tie = 1e-12 * (1.0 + b.distance_sq);
    return a.distance_sq < b.distance_sq - tie ||
           (a.distance_sq <= b.distance_sq + tie &&
            std::fabs(a.error.heading_error) < std::fabs(b.error.heading_error));
  }

  /// The closest point with progress in [lo, hi]; the route's ends extend when asked.
  PieceProjection search(const Pose2D& pose, double lo, double hi, bool extend_start,
                         bool extend_end) const noexcept {
    const std::size_t last = pieces_.size() - 1;
    PieceProjection best;
    bool found = false;  // the first piece searched is always taken
    for (std::size_t i = piece_at(lo); i <= last && starts_[i] <= hi; ++i) {
      const double begin = starts_[i];
      const double from = std::max(lo - begin, 0.0);
      const double to = std::min(hi - begin, pieces_[i].length());
      PieceProjection p = pieces_[i].closest(pose, std::min(from, to), to, extend_start && i == 0,
                                             extend_end && i == last);
      // Ties go to the piece driven next, except that a closed route's end loses them to its
      // start (the lap begins there).
      const bool seam = closed_ && i == last && p.error.progress >= pieces_[i].length();
      p.error.progress += begin;
      if (!found || (seam ? closer(p, best) : !closer(best, p))) {
        best = p;
        found = true;
      }
    }
    return best;
  }

  /// The error of a search's answer, its progress wrapped into the lap on a closed route.
  PathError finish(PieceProjection p) const noexcept {
    if (closed_) {
      p.error.progress = wrap_progress(p.error.progress);
    }
    return p.error;
  }

  std::vector<PathPiece> pieces_;
  std::vector<double> starts_;  ///< progress at each piece's start, then length()
  std::vector<RouteCorner> corners_;
  bool closed_ = false;
};

/// A robot's way along a route (the Path concept): each project() searches within window_m of
/// the progress it returned last and remembers the answer, so the projection follows the robot
/// through a crossing instead of jumping to the other branch. The window must exceed what the
/// robot drives between two projections and stay below the progress between two passes of one
/// place (figure-eight: 2 pi m); 1 m fits both at 0.1-0.4 m/s. project() is const for the Path
/// concept but updates that memory: one tracker per robot, not shared between threads. The
/// route must outlive the tracker.
class RouteTracker {
public:
  explicit RouteTracker(const Route& route, double window_m = 1.0, double start_progress = 0.0)
      : route_(&route), window_m_(window_m) {
    require_parameter(std::isfinite(window_m) && window_m > 0.0, "RouteTracker.window_m", window_m,
                      "must be finite and > 0");
    reset(start_progress);
  }

  PathError project(const Pose2D& pose) const noexcept {
    const PathError e = route_->project_near(pose, progress_, window_m_);
    if (!is_finite(pose)) {
      return e;  // not a pose: the memory stays as it was
    }
    if (route_->closed()) {
      const double half = 0.5 * route_->length();
      if (e.progress < progress_ - half) {
        ++laps_;
      } else if (e.progress > progress_ + half) {
        --laps_;
      }
    }
    progress_ = e.progress;
    return e;
  }
  double length() const noexcept { return route_->length(); }

  /// Starts again at `progress` (lap count 0), e.g. where an episode puts the robot.
  void reset(double progress) {
    require_parameter(std::isfinite(progress), "RouteTracker.progress", progress, "must be finite");
    progress_ = route_->closed() ? route_->wrap_progress(progress) : progress;
    laps_ = 0;
  }
  /// Starts again at the closest point of the whole route to `pose`; where another point within
  /// the window of `progress_hint` is as close (within tie_m: a figure-eight's crossing, where
  /// both loops pass with one heading), at that one. The default hint is the route's start,
  /// where an episode places the robot.
  void relocate(const Pose2D& pose, double progress_hint = 0.0) {
    const PathError anywhere = route_->project(pose);
    const PathError near = route_->project_near(pose, progress_hint, window_m_);
    reset(std::fabs(near.cross_track) <= std::fabs(anywhere.cross_track) + tie_m
              ? near.progress
              : anywhere.progress);
  }
  /// Two points this close in distance to a pose are a tie (m).
  static constexpr double tie_m = 0.01;

  /// The progress of the last projection.
  double progress() const noexcept { return progress_; }
  /// Laps completed since the last reset (a closed route's seam crossed forwards, less
  /// backwards).
  long laps() const noexcept { return laps_; }
  /// Progress counting the laps: laps() * length() + progress().
  double total_progress() const noexcept {
    return route_->closed() ? static_cast<double>(laps_) * route_->length() + progress_ : progress_;
  }
  const Route& route() const noexcept { return *route_; }

private:
  const Route* route_;
  double window_m_;
  mutable double progress_ = 0.0;
  mutable long laps_ = 0;
};

}  // namespace qrecover
