// LapPath: a robot's way round a route (route.hpp) as the trainer's Path. Progress counts
// from where the episode began; a closed route's episode is a number of laps. Only the poses the
// robot reports move it (follow()); project() searches near them and changes nothing.
#pragma once

#include "qrecover/geometry/angles.hpp"
#include "qrecover/geometry/path.hpp"
#include "qrecover/geometry/pose.hpp"
#include "qrecover/geometry/route.hpp"

#include <cmath>
#include <cstddef>
#include <optional>

namespace qrecover {

/// A robot's way round a route as the trainer's Path: the route's error with the progress
/// counted from the start of the episode, and length() the episode's laps of a closed route
/// (the route, open). Only the robot's reported poses move its memory of where it is (follow(),
/// once a tick): project() searches near it and changes nothing, so the predictions the trainer
/// and the lane make of poses that may never happen cannot drag it off. The search window,
/// 3 m, covers what the lane predicts ahead (6 s at up to 0.4 m/s, 2.4 m) and stays below
/// half the progress between two passes of one place (figure-eight: 2 pi m), so a crossing
/// does not jump branches.
class LapPath {
public:
  explicit LapPath(const Route& route) : tracker_(route) {}

  PathError project(const Pose2D& pose) const noexcept {
    const Route& route = tracker_.route();
    PathError e = route.project_near(pose, tracker_.progress(), window_m);
    double total = e.progress;
    if (route.closed()) {
      const double lap = route.length();
      double laps = static_cast<double>(tracker_.laps());
      if (e.progress < tracker_.progress() - 0.5 * lap) {
        laps += 1.0;
      } else if (e.progress > tracker_.progress() + 0.5 * lap) {
        laps -= 1.0;
      }
      total = laps * lap + e.progress;
    }
    // A pose nearer the side after the corner ahead than the line in (near the corner, off the
    // line), or past the corner, is still on its way along the line in: the robot stops there.
    if (corner_) {
      const PathError in = on_line_in(pose);
      if (total > corner_total_ || in.progress + origin_ > corner_total_) {
        return in;
      }
    }
    e.progress = total - origin_;
    return e;
  }
  /// Metres along the route from `pose` to the corner ahead (negative past it), or none.
  std::optional<double> to_corner(const Pose2D& pose) const noexcept {
    if (!corner_) {
      return std::nullopt;
    }
    return corner_total_ - origin_ - project(pose).progress;
  }
  double length() const noexcept {
    return tracker_.route().closed() ? static_cast<double>(laps_) * tracker_.length()
                                     : tracker_.length();
  }

  /// The robot reported `pose`: the memory follows it; the route's error there (the route's
  /// own progress).
  PathError follow(const Pose2D& pose) noexcept { return tracker_.project(pose); }
  /// An episode of `laps` laps starts with the robot placed at `pose`.
  void restart(const Pose2D& pose, std::size_t laps) {
    tracker_.relocate(pose);
    origin_ = tracker_.total_progress();
    laps_ = laps;
  }
  /// The next episode of `laps` laps continues from where the robot is (a closed route): it
  /// starts where the last one's goal was when that was reached, else where the robot stands.
  void continue_with(std::size_t laps) {
    const double goal = origin_ + length();
    origin_ = tracker_.total_progress() >= goal ? goal : tracker_.total_progress();
    laps_ = laps;
  }
  const RouteTracker& tracker() const noexcept { return tracker_; }

  /// The robot stops at `corner` (at total progress `total`, RouteTracker::total_progress) and
  /// turns there: until told otherwise a pose past it, or nearer the side after it than the line
  /// in, lies on the line it arrives along, as past an open route's end, not off the route (the
  /// lane's and the trainer's predictions see the stop ahead, not a wall or the next side's
  /// near edge). None: no corner ahead.
  void stop_at(const std::optional<RouteCorner>& corner, double total) noexcept {
    corner_ = corner;
    corner_total_ = total;
  }

private:
  static constexpr double window_m = 3.0;

  /// The error of `pose` from the line in to the corner ahead, extended past it.
  PathError on_line_in(const Pose2D& pose) const noexcept {
    const double cx = std::cos(corner_->heading_in);
    const double cy = std::sin(corner_->heading_in);
    const double dx = pose.x - corner_->position.x;
    const double dy = pose.y - corner_->position.y;
    PathError e;
    e.cross_track = dy * cx - dx * cy;
    e.path_heading = wrap_angle(corner_->heading_in);
    e.heading_error = wrap_angle(pose.yaw - corner_->heading_in);
    e.progress = corner_total_ + dx * cx + dy * cy - origin_;
    e.curvature = 0.0;
    return e;
  }

  std::optional<RouteCorner> corner_;
  double corner_total_ = 0.0;
  RouteTracker tracker_;
  double origin_ = 0.0;
  std::size_t laps_ = 1;
};

}  // namespace qrecover
