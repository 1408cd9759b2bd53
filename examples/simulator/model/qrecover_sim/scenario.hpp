// The simulated world an experiment runs in, in command-line units, and how it becomes the
// simulator's parameters. The one place that knows both the flags and qrecover::sim::SimParams.
#pragma once

#include "qrecover/config/learner_config.hpp"
#include "qrecover_sim/sim_robot.hpp"

#include "qrecover/geometry/angles.hpp"
#include "qrecover/random.hpp"
#include "qrecover/training/episode_record.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include <fmt/format.h>

namespace qrecover::sim {

struct Scenario {
  double bias_deg_s = -10.0;  ///< the seed's handicap
  double motor_ratio = 1.0;
  double wheel_radius_scale = 1.0;
  double odom_yaw_drift_deg_per_m = 0.0;
  std::size_t latency_steps = 0;  ///< whole control periods of latency (--latency-steps)
  double latency_s = 0.0;         ///< latency in seconds (--latency-s); excludes latency_steps
  double turn_noise_deg_s = 0.0;
  double pose_noise_m = 0.0;
  bool magni_limits = false;
  double speed_m_s = 0.2;
  double period_s = 0.2;
  double episode_length_m = 4.0;
  bool random_start = false;
  bool shuttle = false;  ///< reset-free: legs back and forth on the line, turns between (--shuttle)
  double start_y_max_m = 0.10;                   ///< random start: |y| up to this
  double start_yaw_max_deg = 10.0;               ///< random start: |yaw| up to this
  std::optional<std::size_t> change_at_episode;  ///< training episodes before the change
  double bias_after_deg_s = 0.0;   ///< the bias after the change (the bias when not given)
  double motor_ratio_after = 1.0;  ///< the motor ratio after the change (the ratio when not given)
  double pass_tolerance_m = 0.05;
  double pass_window_m = 3.0;
  std::size_t max_steps = 0;  ///< 0: three times the steps the episode length needs

  /// Decision cap per episode.
  std::size_t step_cap() const {
    if (max_steps > 0) {
      return max_steps;
    }
    const double nominal = std::ceil(episode_length_m / (speed_m_s * period_s));
    return static_cast<std::size_t>(3.0 * nominal);
  }

  EpisodeSettings episode_settings(bool record_steps) const {
    EpisodeSettings e;
    e.episode_length_m = episode_length_m;
    e.max_steps = step_cap();
    e.pass.tolerance_m = pass_tolerance_m;
    e.pass.window_m = pass_window_m;
    e.record_steps = record_steps;
    e.control_period_s = period_s;
    return e;
  }

  /// The damage beyond the bias, for a summary line: ", latency 0.2 s, motor ratio 0.9, ...";
  /// empty for an otherwise healthy robot.
  std::string damage_summary() const {
    std::string out;
    const auto add = [&out](bool present, std::string text) {
      if (present) {
        out += ", " + text;
      }
    };
    add(latency() > 0.0, fmt::format("latency {} s", latency()));
    add(motor_ratio != 1.0, fmt::format("motor ratio {}", motor_ratio));
    add(wheel_radius_scale != 1.0, fmt::format("wheel radius x{}", wheel_radius_scale));
    add(odom_yaw_drift_deg_per_m != 0.0,
        fmt::format("odometry drift {} deg/m", odom_yaw_drift_deg_per_m));
    add(turn_noise_deg_s > 0.0, fmt::format("turn noise {} deg/s", turn_noise_deg_s));
    add(pose_noise_m > 0.0, fmt::format("pose noise {} m", pose_noise_m));
    add(magni_limits, "Magni acceleration limits");
    return out;
  }

  /// What the runs count: a shuttle's legs, or episodes.
  const char* unit() const noexcept { return shuttle ? "legs" : "episodes"; }

  /// The simulated base's acceleration limits (none without --magni-limits).
  AccelerationLimits acceleration() const noexcept {
    DiffDriveParams robot;
    robot.acceleration_limits = magni_limits;
    return robot.acceleration();
  }

  /// How late commands act (s): latency_s, or latency_steps whole periods.
  double latency() const noexcept {
    return latency_steps > 0 ? static_cast<double>(latency_steps) * period_s : latency_s;
  }

  DamageParams damage(double bias, double ratio) const {
    DamageParams d;
    d.bias_rad_s = deg_to_rad(bias);
    d.motor_ratio = ratio;
    d.wheel_radius_scale = wheel_radius_scale;
    d.odom_yaw_drift_rad_per_m = deg_to_rad(odom_yaw_drift_deg_per_m);
    d.latency_s = latency();
    d.turn_noise_rad_s = deg_to_rad(turn_noise_deg_s);
    d.pose_noise_m = pose_noise_m;
    return d;
  }

  /// The simulator for one run; `final_damage` starts it with the damage after the change.
  SimParams sim_params(std::uint64_t seed, bool final_damage = false) const {
    SimParams p;
    p.robot.acceleration_limits = magni_limits;
    const bool after = final_damage && change_at_episode;
    p.damage =
        after ? damage(bias_after_deg_s, motor_ratio_after) : damage(bias_deg_s, motor_ratio);
    if (change_at_episode && !final_damage) {
      p.change = DamageChange{*change_at_episode, damage(bias_after_deg_s, motor_ratio_after)};
    }
    p.period_s = period_s;
    p.start = Pose2D{0.0, 0.0, 0.0};
    p.random_start = random_start;
    p.start_bounds.lateral_m = start_y_max_m;
    p.start_bounds.yaw_rad = deg_to_rad(start_yaw_max_deg);
    p.seed = seed;
    p.validate();
    return p;
  }

  /// The path every run drives: the line through the nominal start along its heading.
  static StraightLine path() { return StraightLine({0.0, 0.0}, 0.0); }
};

/// Seed of stream `stream` of run `index` under base seed `base`: a pure function, so results
/// never depend on which thread ran which run. Run 0 of an experiment with --seed S uses the
/// same seeds as `train --seed S`.
inline std::uint64_t derive_seed(std::uint64_t base, std::uint64_t index, std::uint64_t stream) {
  std::uint64_t state = base;
  std::uint64_t h = splitmix64(state);
  state = h ^ (index * 0xD1B54A32D192ED03ULL);
  h = splitmix64(state);
  state = h ^ (stream * 0x8CB92BA72F3D8DD7ULL);
  return splitmix64(state);
}

inline constexpr std::uint64_t robot_stream = 1;
inline constexpr std::uint64_t learner_stream = 2;

}  // namespace qrecover::sim
