// RouteDriver: any RobotIO driving a route (route.hpp), itself a RobotIO for the trainer.
//
//   episodes     an open route starts every episode at its start (the robot's begin_episode,
//                its reset); a closed one only the first: every later episode, evaluations too,
//                goes on from where the last ended (the robot's optional continue_episode), its
//                commands still in flight (in_motion()). An evaluation drives evaluation_laps
//                laps, a training episode one.
//   the path     path(), a LapPath: the trainer's Path, following the robot's reported poses
//                once a tick.
//   corners      at a turn-in-place corner (RouteCorner) the speed is cut so that the robot stops
//                on the corner (the commands in flight counted), TurnInPlace turns it to the
//                route's direction out, held on the line out, and it drives on; with
//                gap_after_turn the first pose after the turn is missing, so that a trainer
//                learns nothing across the turn.
//   metrics      per episode: the worst |cross-track| away from corners, the corner error.
//
// Optional members of the robot it drives:
//   void continue_episode(const EpisodeStart&)  a closed route's next lap begins, no reset
//   const Pose2D& true_pose() const             the corner error is measured on it (a
//                                               simulator's truth); without it on the pose
// No allocation per tick: the route's marks are sized at construction.
#pragma once

#include "qrecover/detail/detect.hpp"
#include "qrecover/error.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/geometry/lap_path.hpp"
#include "qrecover/geometry/path.hpp"
#include "qrecover/geometry/pose.hpp"
#include "qrecover/geometry/route.hpp"
#include "qrecover/robot/robot_io.hpp"
#include "qrecover/robot/turn_in_place.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

namespace qrecover {

/// How a corner turned in place ended: the pose's distance from the corner point and its
/// heading's from the route's direction out (the worst of each, over the corners counted).
struct CornerError {
  double position_m = 0.0;
  double heading_rad = 0.0;
  std::size_t corners = 0;

  void add(const CornerError& c) noexcept {
    position_m = std::max(position_m, c.position_m);
    heading_rad = std::max(heading_rad, c.heading_rad);
    corners += c.corners;
  }
};

/// What a route episode showed besides the trainer's summary (docs/metrics.md).
struct RouteEpisodeMetrics {
  /// The largest |cross-track| of the reported pose more than settle_m past a corner.
  double away_from_corners_max_m = 0.0;
  CornerError corner;
};

struct RouteDriverParams {
  std::size_t evaluation_laps = 1;  ///< laps an evaluation drives
  bool gap_after_turn = true;       ///< no pose for the first tick after a corner's turn
  /// The corners' turn in place. Its period and latency must be the robot's: the stop before a
  /// corner counts the commands in flight over that latency.
  TurnInPlaceParams turn = corner_turn();

  /// A corner's heading within 1 degree: well within 2.
  static TurnInPlaceParams corner_turn() noexcept {
    TurnInPlaceParams t;
    t.tolerance_rad = deg_to_rad(1.0);
    return t;
  }
  void validate() const {
    require_parameter(evaluation_laps >= 1, "RouteDriverParams.evaluation_laps", evaluation_laps,
                      "must be >= 1");
    turn.validate();
  }
};

template <class Robot>
class RouteDriver {
public:
  /// Metres after a corner (a turn in place, or where the curvature changes) before the
  /// away-from-corners metric counts.
  static constexpr double settle_m = 0.5;

  /// Drives `route` on `robot` (both outlive the driver).
  RouteDriver(Robot& robot, const Route& route, const RouteDriverParams& params)
      : robot_(robot), path_(route), params_(validated(params)), turn_(params_.turn) {
    const std::vector<PathPiece>& pieces = route.pieces();
    double progress = 0.0;
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      const double before = pieces[(i + pieces.size() - 1) % pieces.size()].curvature();
      const bool joint = i > 0 || route.closed();
      if (joint && pieces[i].curvature() != before) {
        curvature_changes_.push_back(progress);
      }
      progress += pieces[i].length();
    }
    for (const RouteCorner& c : route.corners()) {
      corner_marks_.push_back(at_seam(route, c) ? 0.0 : c.progress);
    }
  }

  // ---- RobotIO ---------------------------------------------------------------------------
  std::optional<Pose2D> pose() {
    if (gap_) {
      gap_ = false;
      return std::nullopt;
    }
    decided_on_ = robot_.pose();
    return decided_on_;
  }
  void command(const VelocityCommand& cmd) {
    VelocityCommand sent = cmd;
    // The pose the trainer decided on, else (a stop after the tick) the robot's now.
    const std::optional<Pose2D> now = decided_on_ ? decided_on_ : robot_.pose();
    const std::optional<double> to_go = now ? path_.to_corner(*now) : std::nullopt;
    if (to_go) {
      // Cut the speed so the robot stops on the corner: what is left after the commands in
      // flight have driven, in one period.
      const double in_flight = last_linear_ * params_.turn.latency_s;
      const double room = *to_go - in_flight;
      if (room < sent.linear * params_.turn.period_s) {
        sent.linear = std::max(0.0, room / params_.turn.period_s);
        arriving_ = true;
      }
    }
    send(sent);
  }
  bool wait_for_tick() {
    decided_on_.reset();
    if (!robot_.wait_for_tick()) {
      return false;
    }
    follow();
    return !arriving_ || turn_at_corner();
  }
  bool begin_episode(const EpisodeStart& start) {
    const std::size_t laps = start.mode == EpisodeMode::evaluate ? params_.evaluation_laps : 1;
    decided_on_.reset();
    in_motion_ = path_.tracker().route().closed() && episodes_ > 0;
    if (in_motion_) {
      if constexpr (detail::is_detected_v<detail::continue_episode_t, Robot>) {
        robot_.continue_episode(start);
      }
      path_.continue_with(laps);
    } else {
      if (!robot_.begin_episode(start)) {
        return false;
      }
      const std::optional<Pose2D> placed = robot_.pose();
      if (!placed) {
        return false;  // a robot that begins an episode has a pose
      }
      path_.restart(*placed, laps);
      arriving_ = false;
      last_linear_ = 0.0;
      turned_total_ = seam_behind_start();
    }
    ++episodes_;
    episode_ = {};
    if (start.mode == EpisodeMode::evaluate) {
      evaluation_ = {};
    }
    evaluating_ = start.mode == EpisodeMode::evaluate;
    // A lap that ended on the robot's stop at the seam's corner (its goal reached as it
    // arrived) still owes that turn: aiming anew from past the seam would turn it to the next
    // corner's heading (a square's lap started facing 90 degrees off in 23 % of the seeds).
    if (!arriving_) {
      aim_at_next_corner();
    }
    return true;
  }

  /// A closed route's later laps go on from the last one's motion, its commands in flight.
  bool in_motion() const noexcept { return in_motion_; }

  // ---- route ------------------------------------------------------------------------------
  /// The Path the trainer follows (it lives as long as this driver).
  const LapPath& path() const noexcept { return path_; }
  const Route& route() const noexcept { return path_.tracker().route(); }
  Robot& robot() noexcept { return robot_; }
  const RouteDriverParams& params() const noexcept { return params_; }
  /// The latest evaluation's metrics (the one running, or the last that ran).
  const RouteEpisodeMetrics& evaluation() const noexcept { return evaluation_; }
  /// The corners of the whole run.
  const CornerError& corners() const noexcept { return all_corners_; }
  std::size_t turns_timed_out() const noexcept { return timed_out_; }

private:
  static const RouteDriverParams& validated(const RouteDriverParams& p) {
    p.validate();
    return p;
  }

  void send(const VelocityCommand& cmd) {
    last_linear_ = cmd.linear;
    robot_.command(cmd);
  }

  /// The memory follows the reported pose; the away-from-corners metric counts it.
  void follow() {
    const std::optional<Pose2D> reported = robot_.pose();
    if (!reported || !is_finite(*reported)) {
      return;
    }
    const PathError e = path_.follow(*reported);
    if (since_mark(e.progress) >= settle_m) {
      const double off = std::fabs(e.cross_track);
      episode_.away_from_corners_max_m = std::max(episode_.away_from_corners_max_m, off);
      if (evaluating_) {
        evaluation_.away_from_corners_max_m = episode_.away_from_corners_max_m;
      }
    }
  }

  /// Metres driven since the last corner or change of curvature before route progress `p`
  /// (a closed route's lap wraps; an open route's start counts as one).
  double since_mark(double p) const noexcept {
    const Route& route = path_.tracker().route();
    double since = route.closed() ? std::numeric_limits<double>::infinity() : p;
    for (const std::vector<double>* marks : {&curvature_changes_, &corner_marks_}) {
      for (const double m : *marks) {
        double d = p - m;
        if (route.closed() && d < 0.0) {
          d += route.length();
        }
        if (d >= 0.0) {
          since = std::min(since, d);
        }
      }
    }
    return since;
  }

  /// A closed route's corner at its start, where laps start and end: reported at length().
  static bool at_seam(const Route& route, const RouteCorner& c) noexcept {
    return route.closed() && c.progress >= route.length();
  }

  /// A closed route's episode starts on its start, facing out of the corner at the seam: that
  /// corner counts as turned, whichever side of the seam the start pose (noise on it) projects
  /// to. Else the robot would arrive there at the first tick and turn from the lap's end.
  double seam_behind_start() const noexcept {
    const RouteTracker& t = path_.tracker();
    const Route& route = t.route();
    if (route.corners().empty() || !at_seam(route, route.corners().back())) {
      return -std::numeric_limits<double>::infinity();
    }
    return std::round(t.total_progress() / route.length()) * route.length();
  }

  /// The next turn-in-place corner ahead of the robot, in the tracker's total progress.
  void aim_at_next_corner() noexcept {
    next_corner_.reset();
    const RouteTracker& t = path_.tracker();
    const Route& route = t.route();
    // Past the corner just turned at, wherever on it the robot stopped.
    const double here = std::max(t.total_progress(), turned_total_);
    const double lap = route.closed() ? static_cast<double>(t.laps()) * route.length() : 0.0;
    for (int ahead = 0; ahead < 2 && !next_corner_; ++ahead) {
      for (const RouteCorner& c : route.corners()) {
        const double at = lap + ahead * route.length() + c.progress;
        if (at > here + 1e-6) {
          next_corner_ = c;
          next_corner_total_ = at;
          break;
        }
      }
      if (!route.closed()) {
        break;
      }
    }
    path_.stop_at(next_corner_, next_corner_total_);
  }

  /// Where the corner error is measured: the robot's truth when it has one.
  Pose2D measured_pose(const Pose2D& reported) const {
    if constexpr (detail::is_detected_v<detail::true_pose_t, Robot>) {
      return robot_.true_pose();
    } else {
      return reported;
    }
  }

  /// Stopped at the corner: turn to the direction out (from rest to rest) and count the error.
  /// False when the robot stops ticking (a shutdown) during the turn.
  bool turn_at_corner() {
    arriving_ = false;
    const RouteCorner corner = *next_corner_;
    // Held on the line out: the offset the stop left across it is driven off while turning.
    turn_.begin_held_on(corner.heading_out, StraightLine(corner.position, corner.heading_out));
    while (!turn_.done()) {
      const std::optional<Pose2D> now = robot_.pose();
      if (!now) {
        // No pose (a RobotIO's stale one): stop; the trainer, seeing none either, ends the
        // episode, and the turn is owed from the start when the next tick has a pose.
        send(stop_command);
        arriving_ = true;
        return true;
      }
      send(turn_.step(*now));
      if (!robot_.wait_for_tick()) {
        return false;
      }
    }
    timed_out_ += turn_.status() == TurnStatus::timed_out ? 1U : 0U;
    if (const std::optional<Pose2D> after = robot_.pose()) {
      const Pose2D at = measured_pose(*after);
      CornerError e;
      e.position_m = std::hypot(at.x - corner.position.x, at.y - corner.position.y);
      e.heading_rad = std::fabs(wrap_angle(at.yaw - corner.heading_out));
      e.corners = 1;
      episode_.corner.add(e);
      all_corners_.add(e);
      if (evaluating_) {
        evaluation_.corner = episode_.corner;
      }
    }
    // The windowed search at the joint takes the piece whose heading the robot now has.
    follow();
    turned_total_ = next_corner_total_;
    aim_at_next_corner();
    gap_ = params_.gap_after_turn;
    return true;
  }

  Robot& robot_;
  LapPath path_;
  RouteDriverParams params_;
  TurnInPlace<> turn_;
  std::vector<double> curvature_changes_;  ///< route progress where the curvature changes
  std::vector<double> corner_marks_;       ///< route progress of the turn-in-place corners
  std::optional<RouteCorner> next_corner_;
  double next_corner_total_ = 0.0;
  double turned_total_ = -std::numeric_limits<double>::infinity();
  double last_linear_ = 0.0;          ///< of the last command sent: the stop counts it in flight
  std::optional<Pose2D> decided_on_;  ///< the pose pose() gave since the last tick
  bool arriving_ = false;
  bool in_motion_ = false;
  bool gap_ = false;
  std::size_t episodes_ = 0;
  bool evaluating_ = false;
  RouteEpisodeMetrics episode_;
  RouteEpisodeMetrics evaluation_;
  CornerError all_corners_;
  std::size_t timed_out_ = 0;
};

}  // namespace qrecover
