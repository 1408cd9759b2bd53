// Driving a route in the simulator: the route a run names (a named route or a route file), the
// Path the trainer follows on it (progress counted from where the episode began, one lap of a
// closed route an episode) and the RobotIO around a SimRobot that drives closed routes
// reset-free, lap after lap.
#pragma once

#include "qrecover_sim/scenario.hpp"
#include "qrecover_sim/shuttle.hpp"
#include "qrecover_sim/sim_robot.hpp"

#include <qrecover/error.hpp>
#include <qrecover/geometry/named_routes.hpp>
#include <qrecover/geometry/route.hpp>
#include <qrecover/io/route_file.hpp>
#include <qrecover/robot/robot_io.hpp>
#include <qrecover/robot/turn_in_place.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace qrecover::sim {

/// The route `name_or_file` names: one of route_names, else a route file (io::load_route,
/// whose errors name the file and line). A name that is neither is refused listing the names.
inline Route route_named(const std::string& name_or_file) {
  for (const auto name : route_names) {
    if (name_or_file == name) {
      return named_route(name_or_file);
    }
  }
  std::error_code ec;
  if (!std::filesystem::exists(name_or_file, ec)) {
    throw InvalidParameter(fmt::format("invalid route '{}': neither a route name ({}) nor a file",
                                       name_or_file, fmt::join(route_names, ", ")));
  }
  return io::load_route(name_or_file);
}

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

/// How a corner turned in place ended: the true pose's distance from the corner point and its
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

/// A SimRobot driving a route: an open route starts every episode at its start (as the line);
/// a closed one only the first, every later episode (evaluations too) continuing from where the
/// last ended, no reset. An evaluation drives `evaluation_laps` laps, a training episode one.
/// At a turn-in-place corner (RouteCorner) the robot stops on the corner (the command is cut so
/// that it arrives there, the commands in flight counted), turns in place with TurnInPlace (the
/// damage acting) to the route's direction out, held on the line out, and drives on; with
/// `gap_after_turn` the first pose after the turn is missing, so that a trainer learns nothing
/// across the turn.
class RouteRobot {
public:
  /// Metres after a corner (a turn in place, or where the curvature changes) before the
  /// away-from-corners metric counts.
  static constexpr double settle_m = 0.5;

  RouteRobot(SimRobot& robot, const Route& route, std::size_t evaluation_laps = 1,
             bool gap_after_turn = true)
      : robot_(robot),
        path_(route),
        turn_(corner_turn(robot.params())),
        evaluation_laps_(evaluation_laps),
        gap_after_turn_(gap_after_turn) {
    require_parameter(evaluation_laps >= 1, "--laps", evaluation_laps, "must be >= 1");
    robot_.follow(route);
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
  std::optional<Pose2D> pose() const noexcept {
    if (gap_) {
      gap_ = false;
      return std::nullopt;
    }
    return robot_.pose();
  }
  void command(const VelocityCommand& cmd) {
    VelocityCommand sent = cmd;
    // The pose the trainer just decided on: a SimRobot always reports one.
    if (const std::optional<double> to_go = path_.to_corner(*robot_.pose())) {
      // Cut the speed so the robot stops on the corner: what is left after the commands in
      // flight have driven, in one period.
      const SimParams& p = robot_.params();
      const double in_flight = robot_.held_command().linear * robot_.active_damage().latency_s;
      const double room = *to_go - in_flight;
      if (room < sent.linear * p.period_s) {
        sent.linear = std::max(0.0, room / p.period_s);
        arriving_ = true;
      }
    }
    robot_.command(sent);
  }
  bool wait_for_tick() {
    robot_.wait_for_tick();
    follow();
    if (arriving_) {
      turn_at_corner();
    }
    return true;
  }
  bool begin_episode(const EpisodeStart& start) {
    const std::size_t laps = start.mode == EpisodeMode::evaluate ? evaluation_laps_ : 1;
    in_motion_ = path_.tracker().route().closed() && episodes_ > 0;
    if (in_motion_) {
      robot_.count_episode(start);
      path_.continue_with(laps);
    } else {
      robot_.begin_episode(start);
      path_.restart(*robot_.pose(), laps);
      arriving_ = false;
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
  /// The Path the trainer follows (it lives as long as this robot).
  const LapPath& path() const noexcept { return path_; }
  SimRobot& robot() noexcept { return robot_; }
  /// The latest evaluation's metrics (the one running, or the last that ran).
  const RouteEpisodeMetrics& evaluation() const noexcept { return evaluation_; }
  /// The corners of the whole run.
  const CornerError& corners() const noexcept { return all_corners_; }
  std::size_t turns_timed_out() const noexcept { return timed_out_; }

private:
  static TurnInPlaceParams corner_turn(const SimParams& p) {
    TurnInPlaceParams t;
    t.tolerance_rad = deg_to_rad(1.0);  // the corner's heading, well within 2 degrees
    return with_robot_timing(t, p);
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

  /// Stopped at the corner: turn to the direction out (from rest to rest) and count the error.
  void turn_at_corner() {
    arriving_ = false;
    const RouteCorner corner = *next_corner_;
    // Held on the line out: the offset the stop left across it is driven off while turning.
    turn_.begin_held_on(corner.heading_out, StraightLine(corner.position, corner.heading_out));
    while (!turn_.done()) {
      robot_.command(turn_.step(*robot_.pose()));
      robot_.wait_for_tick();
    }
    timed_out_ += turn_.status() == TurnStatus::timed_out ? 1U : 0U;
    const Pose2D& truth = robot_.true_pose();
    CornerError e;
    e.position_m = std::hypot(truth.x - corner.position.x, truth.y - corner.position.y);
    e.heading_rad = std::fabs(wrap_angle(truth.yaw - corner.heading_out));
    e.corners = 1;
    episode_.corner.add(e);
    all_corners_.add(e);
    if (evaluating_) {
      evaluation_.corner = episode_.corner;
    }
    // The windowed search at the joint takes the piece whose heading the robot now has.
    follow();
    turned_total_ = next_corner_total_;
    aim_at_next_corner();
    gap_ = gap_after_turn_;
  }

  SimRobot& robot_;
  LapPath path_;
  TurnInPlace<> turn_;
  std::size_t evaluation_laps_;
  bool gap_after_turn_;
  std::vector<double> curvature_changes_;  ///< route progress where the curvature changes
  std::vector<double> corner_marks_;       ///< route progress of the turn-in-place corners
  std::optional<RouteCorner> next_corner_;
  double next_corner_total_ = 0.0;
  double turned_total_ = -std::numeric_limits<double>::infinity();
  bool arriving_ = false;
  bool in_motion_ = false;
  mutable bool gap_ = false;
  std::size_t episodes_ = 0;
  bool evaluating_ = false;
  RouteEpisodeMetrics episode_;
  RouteEpisodeMetrics evaluation_;
  CornerError all_corners_;
  std::size_t timed_out_ = 0;
};

static_assert(check_robot_io<RouteRobot>());

/// The route a scenario drives, loaded once for all its runs; none for the line.
inline std::optional<Route> scenario_route(const Scenario& scenario) {
  return scenario.drives_route() ? std::optional<Route>(route_named(scenario.route)) : std::nullopt;
}

/// The simulator of one run placed at the start of `route` (none: the line's origin).
inline SimParams placed_at_start(SimParams p, const std::optional<Route>& route) {
  if (route) {
    p.start = route->start_pose();
  }
  return p;
}

/// Calls `fn(io, path)` with what a run of `scenario` drives on `robot`: the route through a
/// RouteRobot, the shuttle's legs, or the line (today's runs, unchanged; with localization,
/// through the fused pose seeded by `localization_seed`).
/// `gap_after_turn`: RouteRobot's (a learner's run; a PI drives through).
template <class Fn>
decltype(auto) drive_scenario(SimRobot& robot, const Scenario& scenario,
                              const std::optional<Route>& route, std::uint64_t localization_seed,
                              Fn&& fn, bool gap_after_turn = true) {
  if (route) {
    RouteRobot io(robot, *route, scenario.laps, gap_after_turn);
    return fn(io, io.path());
  }
  if (scenario.shuttle) {
    ShuttleRobot io(robot, TurnInPlaceParams{});
    return fn(io, io.path());
  }
  return with_pose_source(robot, scenario, localization_seed,
                          [&](auto& io) { return fn(io, Scenario::path()); });
}

}  // namespace qrecover::sim
