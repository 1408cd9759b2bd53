// What happens to a velocity command between the learner and /cmd_vel: the software handicap
// ("damage" for experiments on a healthy robot), then the Magni's limits. No ROS here.
#pragma once

#include <qrecover/action/action_set.hpp>
#include <qrecover/error.hpp>
#include <qrecover/geometry/angles.hpp>

#include <algorithm>
#include <cmath>

namespace qrecover::magni {

/// The Magni's velocity limits (magni_bringup default_robot.yaml).
struct VelocityLimits {
  double max_linear_m_s = 1.0;
  double max_angular_rad_s = 2.0;

  void validate() const {
    require_parameter(std::isfinite(max_linear_m_s) && max_linear_m_s > 0.0, "max_linear_m_s",
                      max_linear_m_s, "must be finite and > 0");
    require_parameter(std::isfinite(max_angular_rad_s) && max_angular_rad_s > 0.0,
                      "max_angular_rad_s", max_angular_rad_s, "must be finite and > 0");
  }
};

/// A software handicap: the right wheel gets `motor_ratio` x its share, and `bias_rad_s` is
/// added to the turn rate, as an unequal motor or a pulling caster would do.
struct Handicap {
  double bias_rad_s = 0.0;
  double motor_ratio = 1.0;
  double wheel_separation_m = 0.33;

  void validate() const {
    require_parameter(std::isfinite(bias_rad_s), "handicap_bias_deg_s", rad_to_deg(bias_rad_s),
                      "must be finite");
    require_parameter(std::isfinite(motor_ratio) && motor_ratio > 0.0, "handicap_motor_ratio",
                      motor_ratio, "must be finite and > 0");
    require_parameter(std::isfinite(wheel_separation_m) && wheel_separation_m > 0.0,
                      "wheel_separation_m", wheel_separation_m, "must be finite and > 0");
  }
  bool active() const noexcept { return bias_rad_s != 0.0 || motor_ratio != 1.0; }
};

/// The command distorted by the handicap (a zero command stays zero: the handicap never moves
/// a robot that was told to stand still; no handicap leaves the command bit-for-bit alone).
inline VelocityCommand apply_handicap(const VelocityCommand& cmd, const Handicap& h) noexcept {
  if (!h.active() || (cmd.linear == 0.0 && cmd.angular == 0.0)) {
    return cmd;
  }
  const double half = 0.5 * h.wheel_separation_m;
  const double left = cmd.linear - cmd.angular * half;
  const double right = h.motor_ratio * (cmd.linear + cmd.angular * half);
  return {0.5 * (left + right), (right - left) / h.wheel_separation_m + h.bias_rad_s};
}

/// Clamped to the limits; a non-finite component gives a full stop.
inline VelocityCommand clamp_to_limits(const VelocityCommand& cmd,
                                       const VelocityLimits& limits) noexcept {
  if (!std::isfinite(cmd.linear) || !std::isfinite(cmd.angular)) {
    return stop_command;
  }
  return {std::clamp(cmd.linear, -limits.max_linear_m_s, limits.max_linear_m_s),
          std::clamp(cmd.angular, -limits.max_angular_rad_s, limits.max_angular_rad_s)};
}

/// Handicap, then limits: what is sent on /cmd_vel for `cmd`.
inline VelocityCommand shape_command(const VelocityCommand& cmd, const Handicap& h,
                                     const VelocityLimits& limits) noexcept {
  return clamp_to_limits(apply_handicap(cmd, h), limits);
}

}  // namespace qrecover::magni
