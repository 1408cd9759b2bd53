// Damage models and what they do to the robot's true motion and to its wheel odometry.
//
// One control (sub-)interval with commanded body velocity (v_c, w_c), b = wheel separation,
// r = nominal wheel radius:
//   commanded wheel ground speeds  s_l = v_c - w_c b/2,  s_r = v_c + w_c b/2
//   right wheel really turns       motor_ratio x commanded; its true radius is
//                                  wheel_radius_scale x r, so s_r' = ratio scale s_r
//   true body velocity             v = (s_l + s_r') / 2,  w = (s_r' - s_l) / b
//                                  + bias + turn noise, then clamped to the limits;
//                                  a stop command (0, 0) leaves the robot still
//   encoders measure the wheels' true rotation; odometry assumes radius r on both wheels:
//     left  s_l^o = v - w b/2,  right  s_r^o = (v + w b/2) / scale
//     v_o = (s_l^o + s_r^o) / 2,  w_o = (s_r^o - s_l^o) / b + yaw_drift |v_o|
// So the motor ratio, the bias and the turn noise are real motion the encoders see (odometry
// follows the truth); a flat tyre is not (odometry reports the right wheel's distance / scale:
// "it says straight while it curves"); the yaw drift exists only in the odometry.
#pragma once

#include "qrecover_sim/diff_drive.hpp"

#include <qrecover/error.hpp>

#include <cmath>
#include <cstddef>
#include <string_view>

namespace qrecover::sim {

/// Composable damage; the defaults are an undamaged robot.
struct DamageParams {
  /// Longest actuation latency accepted (s): the most a learner can be told
  /// (LearnerConfig::latency_s). SimParams also bounds it in control periods.
  static constexpr double max_latency_s = 10.0;

  double bias_rad_s = 0.0;          ///< constant angular-velocity offset (the seed's handicap)
  double motor_ratio = 1.0;         ///< right wheel turns at ratio x commanded
  double wheel_radius_scale = 1.0;  ///< right wheel's true radius / nominal (flat tyre)
  double odom_yaw_drift_rad_per_m = 0.0;  ///< reported yaw drifts from the truth per metre
  double latency_s = 0.0;                 ///< commands act this late (any value, not only periods)
  double turn_noise_rad_s = 0.0;          ///< Gaussian std-dev on the executed turn rate
  double pose_noise_m = 0.0;              ///< Gaussian std-dev on reported x and y

  void validate() const { validate_as("DamageParams"); }

  /// Same, naming fields `<prefix>.<field>` (e.g. "SimParams.damage").
  void validate_as(std::string_view prefix) const {
    const auto fail = [prefix](std::string_view field, auto value, std::string_view rule) {
      throw_invalid_parameter(fmt::format("{}.{}", prefix, field), value, rule);
    };
    if (!std::isfinite(bias_rad_s)) {
      fail("bias_rad_s", bias_rad_s, "must be finite");
    }
    if (!(std::isfinite(motor_ratio) && motor_ratio > 0.0)) {
      fail("motor_ratio", motor_ratio, "must be finite and > 0");
    }
    if (!(std::isfinite(wheel_radius_scale) && wheel_radius_scale > 0.0)) {
      fail("wheel_radius_scale", wheel_radius_scale, "must be finite and > 0");
    }
    if (!std::isfinite(odom_yaw_drift_rad_per_m)) {
      fail("odom_yaw_drift_rad_per_m", odom_yaw_drift_rad_per_m, "must be finite");
    }
    if (!(std::isfinite(latency_s) && latency_s >= 0.0 && latency_s <= max_latency_s)) {
      fail("latency_s", latency_s, fmt::format("must be finite and in [0, {}]", max_latency_s));
    }
    if (!(std::isfinite(turn_noise_rad_s) && turn_noise_rad_s >= 0.0)) {
      fail("turn_noise_rad_s", turn_noise_rad_s, "must be finite and >= 0");
    }
    if (!(std::isfinite(pose_noise_m) && pose_noise_m >= 0.0)) {
      fail("pose_noise_m", pose_noise_m, "must be finite and >= 0");
    }
  }

  /// True when the odometry integrates exactly the true motion.
  bool odometry_is_exact() const noexcept {
    return wheel_radius_scale == 1.0 && odom_yaw_drift_rad_per_m == 0.0;
  }
};

/// Damage that changes during training (re-adaptation experiments).
struct DamageChange {
  /// 0-based count of training episodes begun before the first one with `after`.
  std::size_t at_training_episode = 0;
  DamageParams after;
};

/// Scaling the right wheel's ground speed by `gain` (left unchanged), in body coordinates:
///   v' = (1 + g)/2 v + (g - 1) b/4 w,   w' = (g - 1)/b v + (1 + g)/2 w.
/// Written this way (not via wheel speeds) so that g = 1 is exactly the identity: the
/// difference of two wheel speeds would lose ~1e-16 m/s to cancellation.
struct RightWheelGain {
  double diagonal = 1.0;  ///< (1 + g) / 2
  double w_to_v = 0.0;    ///< (g - 1) b / 4
  double v_to_w = 0.0;    ///< (g - 1) / b

  RightWheelGain() = default;
  RightWheelGain(double gain, double separation) noexcept
      : diagonal(0.5 * (1.0 + gain)),
        w_to_v(0.25 * (gain - 1.0) * separation),
        v_to_w((gain - 1.0) / separation) {}

  BodyVelocity operator()(double v, double w) const noexcept {
    return {diagonal * v + w_to_v * w, v_to_w * v + diagonal * w};
  }
};

/// The model above with its constants precomputed: no division and no branch on the damage
/// kind per step.
class DamagedDrive {
public:
  DamagedDrive() = default;
  DamagedDrive(const DiffDriveParams& robot, const DamageParams& damage) {
    configure(robot, damage);
  }

  void configure(const DiffDriveParams& robot, const DamageParams& damage) noexcept {
    max_linear_ = robot.max_linear_m_s;
    max_angular_ = robot.max_angular_rad_s;
    actuation_ = {damage.motor_ratio * damage.wheel_radius_scale, robot.wheel_separation_m};
    encoders_ = {1.0 / damage.wheel_radius_scale, robot.wheel_separation_m};
    bias_ = damage.bias_rad_s;
    yaw_drift_ = damage.odom_yaw_drift_rad_per_m;
  }

  /// True body velocity for a commanded one, with `turn_noise` (rad/s) added to the turn rate.
  /// A drive commanded to stop stays still: bias and noise act only while the motors drive.
  BodyVelocity truth(double v_cmd, double w_cmd, double turn_noise) const noexcept {
    if (v_cmd == 0.0 && w_cmd == 0.0) {
      return {};
    }
    const BodyVelocity wheels = actuation_(v_cmd, w_cmd);
    return {clamp_abs(wheels.linear, max_linear_),
            clamp_abs(wheels.angular + bias_ + turn_noise, max_angular_)};
  }

  /// What wheel odometry reports while the body truly moves at `truth`.
  BodyVelocity odometry(const BodyVelocity& truth) const noexcept {
    BodyVelocity reported = encoders_(truth.linear, truth.angular);
    reported.angular += yaw_drift_ * std::fabs(reported.linear);
    return reported;
  }

private:
  double max_linear_ = 1.0;
  double max_angular_ = 2.0;
  RightWheelGain actuation_{};
  RightWheelGain encoders_{};
  double bias_ = 0.0;
  double yaw_drift_ = 0.0;
};

}  // namespace qrecover::sim
