// Differential-drive geometry and limits (Magni defaults), and exact integration of a constant
// body velocity over an interval.
#pragma once

#include <qrecover/error.hpp>
#include <qrecover/geometry/angles.hpp>
#include <qrecover/geometry/pose.hpp>

#include <algorithm>
#include <cmath>
#include <string_view>

namespace qrecover::sim {

/// The robot's geometry and limits; defaults are the Magni's (docs/simulator.md).
struct DiffDriveParams {
  double wheel_separation_m = 0.33;
  double wheel_radius_m = 0.1015;
  double max_linear_m_s = 1.0;
  double max_angular_rad_s = 2.0;
  bool acceleration_limits = false;  ///< --magni-limits
  double max_linear_accel_m_s2 = 1.1;
  double max_angular_accel_rad_s2 = 5.0;
  /// Longest sub-step while a velocity ramps (acceleration limits only).
  double accel_substep_s = 0.01;

  void validate() const { validate_as("DiffDriveParams"); }

  /// Same, naming fields `<prefix>.<field>` (e.g. "SimParams.robot").
  void validate_as(std::string_view prefix) const {
    const auto positive = [prefix](double value, std::string_view field) {
      if (!(std::isfinite(value) && value > 0.0)) {
        throw_invalid_parameter(fmt::format("{}.{}", prefix, field), value,
                                "must be finite and > 0");
      }
    };
    positive(wheel_separation_m, "wheel_separation_m");
    positive(wheel_radius_m, "wheel_radius_m");
    positive(max_linear_m_s, "max_linear_m_s");
    positive(max_angular_rad_s, "max_angular_rad_s");
    positive(max_linear_accel_m_s2, "max_linear_accel_m_s2");
    positive(max_angular_accel_rad_s2, "max_angular_accel_rad_s2");
    positive(accel_substep_s, "accel_substep_s");
  }
};

/// Body velocity: forward (m/s) and turn rate (rad/s, > 0 counter-clockwise).
struct BodyVelocity {
  double linear = 0.0;
  double angular = 0.0;
};

/// sin(x) / x. For |x| < 0.1 (every turn of the seed's actions in one period) a Taylor
/// polynomial: its first omitted term, x^10 / 11!, is below 3e-18, so it is exact to double
/// precision and saves a sin() call; beyond it, sin(x) / x.
inline double sinc(double x) noexcept {
  if (std::fabs(x) < 0.1) {
    const double x2 = x * x;
    return 1.0 +
           x2 * (-1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0 + x2 * (1.0 / 362880.0))));
  }
  return std::sin(x) / x;
}

/// Moves `pose` along the exact arc of a constant (v, w) held for `dt` seconds.
///
/// The displacement is the arc's chord: length v dt sinc(w dt / 2), pointing along the heading
/// at mid-interval. This form has no 1/w, so it loses nothing when the arc is (nearly) straight.
inline void integrate_arc(Pose2D& pose, double v, double w, double dt) noexcept {
  const double half_turn = 0.5 * w * dt;
  const double chord = v * dt * sinc(half_turn);
  const double mid_heading = pose.yaw + half_turn;
  pose.x += chord * std::cos(mid_heading);
  pose.y += chord * std::sin(mid_heading);
  pose.yaw = wrap_angle(pose.yaw + 2.0 * half_turn);
}

inline double clamp_abs(double value, double limit) noexcept {
  return std::clamp(value, -limit, limit);
}

/// A velocity that moves from `from` toward `to` at `accel` per second and then holds `to`.
struct Ramp {
  double from = 0.0;
  double to = 0.0;
  double accel = 1.0;

  /// Seconds until `to` is reached.
  double duration() const noexcept { return std::fabs(to - from) / accel; }

  double value(double t) const noexcept {
    return t >= duration() ? to : from + std::copysign(accel * t, to - from);
  }

  /// Exact mean over [t0, t1] (t1 > t0), so integrated quantities (yaw) stay exact.
  double mean(double t0, double t1) const noexcept {
    return (integral(t1) - integral(t0)) / (t1 - t0);
  }

private:
  double integral(double t) const noexcept {
    const double t_end = duration();
    const double ramping = std::min(t, t_end);
    const double ramp_part =
        from * ramping + std::copysign(0.5 * accel * ramping * ramping, to - from);
    return ramp_part + (t > t_end ? to * (t - t_end) : 0.0);
  }
};

}  // namespace qrecover::sim
