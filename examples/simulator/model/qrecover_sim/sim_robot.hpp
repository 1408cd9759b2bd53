// A simulated, optionally damaged Magni that satisfies qrecover's RobotIO.
//
// The learner sees the ODOMETRY pose (pose()); true_pose() is the ground truth. See
// damage.hpp and docs/simulator.md for what each damage does to either.
#pragma once

#include "qrecover_sim/damage.hpp"
#include "qrecover_sim/diff_drive.hpp"
#include "qrecover_sim/gaussian.hpp"

#include <qrecover/action/action_set.hpp>
#include <qrecover/error.hpp>
#include <qrecover/geometry/angles.hpp>
#include <qrecover/geometry/path.hpp>
#include <qrecover/geometry/pose.hpp>
#include <qrecover/geometry/route.hpp>
#include <qrecover/random.hpp>
#include <qrecover/robot/command_latency.hpp>
#include <qrecover/robot/robot_io.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace qrecover::sim {

/// Half-widths of the random start: offset across the path and heading offset from it.
struct StartBounds {
  double lateral_m = 0.10;
  double yaw_rad = deg_to_rad(10.0);
};

struct SimParams {
  /// Longest latency in control periods: the command ring holds this many and two more.
  static constexpr std::size_t max_latency_periods = 1000;
  /// Shortest control period: 1 kHz, the fake Magni's fastest odometry. Shorter is no robot's
  /// control loop and only makes episodes of millions of steps (--period 1e-9: hours each).
  static constexpr double min_period_s = 1e-3;

  DiffDriveParams robot;
  DamageParams damage;
  std::optional<DamageChange> change;
  double period_s = 0.2;  ///< control period
  Pose2D start{};         ///< the path is the line through start along start.yaw
  bool random_start = false;
  StartBounds start_bounds{};
  std::uint64_t seed = 0;  ///< seeds the random start and all noise

  void validate() const {
    require_parameter(std::isfinite(period_s) && period_s > 0.0, "SimParams.period_s", period_s,
                      "must be finite and > 0");
    require_parameter(period_s >= min_period_s, "SimParams.period_s", period_s,
                      fmt::format("must be at least {} s", min_period_s));
    require_parameter(std::isfinite(start.x), "SimParams.start.x", start.x, "must be finite");
    require_parameter(std::isfinite(start.y), "SimParams.start.y", start.y, "must be finite");
    require_parameter(std::isfinite(start.yaw), "SimParams.start.yaw", start.yaw, "must be finite");
    require_parameter(std::isfinite(start_bounds.lateral_m) && start_bounds.lateral_m >= 0.0,
                      "SimParams.start_bounds.lateral_m", start_bounds.lateral_m,
                      "must be finite and >= 0");
    require_parameter(std::isfinite(start_bounds.yaw_rad) && start_bounds.yaw_rad >= 0.0 &&
                          start_bounds.yaw_rad <= pi,
                      "SimParams.start_bounds.yaw_rad", start_bounds.yaw_rad,
                      "must be finite and in [0, pi]");
    robot.validate_as("SimParams.robot");
    damage.validate_as("SimParams.damage");
    require_latency_fits(damage, "SimParams.damage.latency_s");
    if (change) {
      change->after.validate_as("SimParams.change.after");
      require_latency_fits(change->after, "SimParams.change.after.latency_s");
    }
  }

  void require_latency_fits(const DamageParams& d, std::string_view field) const {
    require_parameter(
        LatencySplit::of(d.latency_s, period_s).periods <= max_latency_periods, field, d.latency_s,
        fmt::format("must be at most {} control periods of {} s", max_latency_periods, period_s));
  }
};

class SimRobot {
public:
  explicit SimRobot(const SimParams& params)
      : params_(validated(params)),
        path_(StraightLine::from_pose(params_.start)),
        start_rng_(stream_seed(params_.seed, 1)),
        noise_rng_(stream_seed(params_.seed, 2)) {
    apply_damage(params_.damage);
    reset_to(params_.start);
  }

  // ---- RobotIO ---------------------------------------------------------------------------

  /// The odometry-reported pose (with pose noise): what learning sees. Never stale.
  std::optional<Pose2D> pose() const noexcept { return reading(); }

  /// Holds `cmd` (clamped to the robot's limits) until the next command.
  void command(const VelocityCommand& cmd) {
    if (!std::isfinite(cmd.linear) || !std::isfinite(cmd.angular)) {
      throw_invalid_input("SimRobot.command (linear, angular)",
                          fmt::format("({}, {})", cmd.linear, cmd.angular), "must be finite");
    }
    held_ = {clamp_abs(cmd.linear, params_.robot.max_linear_m_s),
             clamp_abs(cmd.angular, params_.robot.max_angular_rad_s)};
  }

  /// Advances one control period. Always true: a simulator never shuts down.
  /// With latency k T + f the period starts with the command sent k + 1 ticks ago for f
  /// seconds and ends with the one sent k ticks ago (the latest when k = 0).
  bool wait_for_tick() noexcept {
    sent_.push(held_);
    const double turn_noise =
        damage_.turn_noise_rad_s > 0.0 ? damage_.turn_noise_rad_s * gaussian_(noise_rng_) : 0.0;
    if (latency_.fraction_s > 0.0) {
      drive_for(sent_.ago(latency_.periods + 1), turn_noise, latency_.fraction_s);
    }
    drive_for(sent_.ago(latency_.periods), turn_noise, params_.period_s - latency_.fraction_s);
    ++ticks_;
    draw_pose_noise();
    true_reach_m_ = std::max(true_reach_m_, std::fabs(true_cross_track_m()));
    return true;
  }
  /// From now on the true pose's reach is measured from `route` (which must outlive the
  /// robot), not the start's line: a RouteRobot drives it.
  void follow(const Route& route) {
    true_route_.emplace(route);
    true_route_->relocate(true_pose_);
  }
  /// The largest |cross-track| of the TRUE pose from the episode's line (or the route followed),
  /// sampled after every tick since construction (a shuttle's turns too: its reversed line is the
  /// same line): what a lane bounds on the floor, whatever the odometry reports.
  double true_max_abs_cross_track_m() const noexcept { return true_reach_m_; }

  /// Resets to the start (randomised within bounds when enabled) and applies a scheduled
  /// damage change. Only training episodes are counted. Always true.
  bool begin_episode(const EpisodeStart& start) {
    continue_episode(start);
    reset_to(params_.random_start ? random_start() : params_.start);
    return true;
  }

  /// What begin_episode does besides the reset: counts a training episode and applies a
  /// scheduled damage change. An episode that goes on from where the last ended (a shuttle's
  /// leg, a closed route's lap: RouteDriver) begins with this alone.
  void continue_episode(const EpisodeStart& start) {
    if (start.mode == EpisodeMode::train) {
      if (params_.change && !change_applied_ &&
          training_episodes_begun_ >= params_.change->at_training_episode) {
        apply_damage(params_.change->after);
        change_applied_ = true;
      }
      ++training_episodes_begun_;
    }
  }

  // ---- simulator ------------------------------------------------------------------------

  const Pose2D& true_pose() const noexcept { return true_pose_; }
  /// The odometry pose without the pose-reading noise.
  const Pose2D& odometry_pose() const noexcept { return odometry_pose_; }
  /// True body velocity at the end of the last period (after damage and limits).
  const BodyVelocity& true_velocity() const noexcept { return true_velocity_; }
  /// Body velocity the odometry reports at the end of the last period.
  const BodyVelocity& odometry_velocity() const noexcept { return odometry_velocity_; }
  /// The latest command (clamped), held until the next; latency delays it.
  const VelocityCommand& held_command() const noexcept { return held_; }

  /// Seconds since the episode began (ticks x period: no accumulated rounding).
  double time_s() const noexcept { return static_cast<double>(ticks_) * params_.period_s; }
  std::size_t ticks() const noexcept { return ticks_; }
  const DamageParams& active_damage() const noexcept { return damage_; }
  std::size_t training_episodes_begun() const noexcept { return training_episodes_begun_; }
  bool damage_change_applied() const noexcept { return change_applied_; }
  StraightLine path() const noexcept { return path_; }
  const SimParams& params() const noexcept { return params_; }

  /// Replaces the active damage now (the ROS fake node). The commands already sent keep their
  /// place: a new latency acts on them too.
  void set_damage(const DamageParams& damage) {
    damage.validate();
    params_.require_latency_fits(damage, "DamageParams.latency_s");
    apply_damage(damage);
  }

  /// Places the robot at `pose` at rest: zero velocity, empty latency queue, odometry = truth,
  /// time 0.
  void reset_to(const Pose2D& pose) {
    if (!is_finite(pose)) {
      throw_invalid_input("SimRobot.reset_to pose (x, y, yaw)",
                          fmt::format("({}, {}, {})", pose.x, pose.y, pose.yaw), "must be finite");
    }
    true_pose_ = {pose.x, pose.y, wrap_angle(pose.yaw)};
    odometry_pose_ = true_pose_;
    odometry_diverged_ = false;
    true_velocity_ = {};
    odometry_velocity_ = {};
    ramp_ = {};
    held_ = stop_command;
    sent_.clear();
    ticks_ = 0;
    draw_pose_noise();
    if (true_route_) {
      true_route_->relocate(true_pose_);
    }
  }

private:
  double true_cross_track_m() const noexcept {
    return true_route_ ? true_route_->project(true_pose_).cross_track
                       : path_.project(true_pose_).cross_track;
  }

  static const SimParams& validated(const SimParams& p) {
    p.validate();
    return p;
  }

  /// Independent generator streams per purpose, so enabling noise does not move the starts.
  static std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) noexcept {
    std::uint64_t state = seed ^ (stream * 0xD1B54A32D192ED03ULL);
    return splitmix64(state);
  }

  void apply_damage(const DamageParams& damage) {
    damage_ = damage;
    drive_.configure(params_.robot, damage_);
    latency_ = LatencySplit::of(damage_.latency_s, params_.period_s);
  }

  void drive_for(const VelocityCommand& cmd, double turn_noise, double dt) noexcept {
    if (params_.robot.acceleration_limits) {
      advance_ramped(cmd, turn_noise, dt);
    } else {
      advance(cmd.linear, cmd.angular, turn_noise, dt);
    }
  }

  Pose2D random_start() noexcept {
    const StartBounds& b = params_.start_bounds;
    const double lateral = (2.0 * uniform01(start_rng_) - 1.0) * b.lateral_m;
    const double yaw_offset = (2.0 * uniform01(start_rng_) - 1.0) * b.yaw_rad;
    const Pose2D& s = params_.start;
    // Offset along the path's left normal.
    return {s.x - lateral * std::sin(s.yaw), s.y + lateral * std::cos(s.yaw), s.yaw + yaw_offset};
  }

  /// One interval of constant commanded velocity: exact arcs for truth and odometry.
  void advance(double v_cmd, double w_cmd, double turn_noise, double dt) noexcept {
    true_velocity_ = drive_.truth(v_cmd, w_cmd, turn_noise);
    integrate_arc(true_pose_, true_velocity_.linear, true_velocity_.angular, dt);
    if (!odometry_diverged_ && damage_.odometry_is_exact()) {
      odometry_pose_ = true_pose_;  // saves the second arc while nothing separates them
      odometry_velocity_ = true_velocity_;
      return;
    }
    odometry_diverged_ = true;
    odometry_velocity_ = drive_.odometry(true_velocity_);
    integrate_arc(odometry_pose_, odometry_velocity_.linear, odometry_velocity_.angular, dt);
  }

  /// With acceleration limits the commanded velocity ramps toward `target` for `dt` seconds; the
  /// ramp is cut into sub-steps of at most accel_substep_s, each an exact arc at the ramp's exact
  /// mean velocity.
  void advance_ramped(const VelocityCommand& target, double turn_noise, double dt) noexcept {
    const DiffDriveParams& r = params_.robot;
    ramp_ = drive_ramped(ramp_, target, r.acceleration(), dt, r.accel_substep_s,
                         [&](double v, double w, double h) { advance(v, w, turn_noise, h); });
    // Report the velocity reached at the end of the period, not the last sub-step's mean.
    true_velocity_ = drive_.truth(ramp_.linear, ramp_.angular, turn_noise);
    odometry_velocity_ = odometry_diverged_ ? drive_.odometry(true_velocity_) : true_velocity_;
  }

  void draw_pose_noise() noexcept {
    if (damage_.pose_noise_m > 0.0) {
      noise_x_ = damage_.pose_noise_m * gaussian_(noise_rng_);
      noise_y_ = damage_.pose_noise_m * gaussian_(noise_rng_);
    } else {
      noise_x_ = 0.0;
      noise_y_ = 0.0;
    }
  }

  Pose2D reading() const noexcept {
    return {odometry_pose_.x + noise_x_, odometry_pose_.y + noise_y_, odometry_pose_.yaw};
  }

  SimParams params_;
  StraightLine path_;
  std::optional<RouteTracker> true_route_;  ///< follow()
  DamageParams damage_;
  DamagedDrive drive_;
  /// Every command sent, newest first: the latency picks from it.
  CommandHistory<SimParams::max_latency_periods + 2> sent_;
  LatencySplit latency_;
  Rng start_rng_;
  Rng noise_rng_;
  GaussianSampler gaussian_;

  Pose2D true_pose_{};
  Pose2D odometry_pose_{};
  bool odometry_diverged_ = false;
  BodyVelocity true_velocity_{};
  BodyVelocity odometry_velocity_{};
  VelocityCommand ramp_{};  ///< commanded velocity reached by the acceleration ramp
  VelocityCommand held_ = stop_command;
  double noise_x_ = 0.0;
  double noise_y_ = 0.0;
  std::size_t ticks_ = 0;  ///< control periods since the episode began
  double true_reach_m_ = 0.0;
  std::size_t training_episodes_begun_ = 0;
  bool change_applied_ = false;
};

static_assert(check_robot_io<SimRobot>());  // the RobotIO concept under C++20

}  // namespace qrecover::sim
