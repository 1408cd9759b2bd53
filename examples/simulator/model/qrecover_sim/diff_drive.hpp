// Differential-drive geometry and limits (Magni defaults) and acceleration ramps; the exact arc
// of a constant velocity is qrecover::integrate_arc (qrecover/geometry/arc.hpp).
#pragma once

#include <qrecover/error.hpp>
#include <qrecover/geometry/angles.hpp>
#include <qrecover/geometry/arc.hpp>
#include <qrecover/geometry/pose.hpp>
#include <qrecover/robot/velocity_ramp.hpp>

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

  /// The limits the ramp applies (none without acceleration_limits).
  AccelerationLimits acceleration() const noexcept {
    return acceleration_limits ? AccelerationLimits{max_linear_accel_m_s2, max_angular_accel_rad_s2}
                               : AccelerationLimits{};
  }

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

inline double clamp_abs(double value, double limit) noexcept {
  return std::clamp(value, -limit, limit);
}

}  // namespace qrecover::sim
