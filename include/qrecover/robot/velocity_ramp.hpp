// A base that cannot change its velocity at once: acceleration limits, the ramp of one velocity
// under a limit, and one ramped interval cut into pieces of exact mean velocity. The simulator
// drives its robot through it and the trainer's prediction its nominal model of the robot.
#pragma once

#include "qrecover/action/action_set.hpp"
#include "qrecover/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string_view>

#include <fmt/format.h>

namespace qrecover {

/// How fast a base may change its forward speed and turn rate; infinite: at once.
struct AccelerationLimits {
  double linear_m_s2 = std::numeric_limits<double>::infinity();
  double angular_rad_s2 = std::numeric_limits<double>::infinity();

  bool none() const noexcept { return std::isinf(linear_m_s2) && std::isinf(angular_rad_s2); }

  /// `owner` names the struct holding it in the messages, e.g. "TrainerParams.acceleration".
  void validate(std::string_view owner = "AccelerationLimits") const {
    require_parameter(!std::isnan(linear_m_s2) && linear_m_s2 > 0.0,
                      fmt::format("{}.linear_m_s2", owner), linear_m_s2,
                      "must be > 0 (infinite: no limit)");
    require_parameter(!std::isnan(angular_rad_s2) && angular_rad_s2 > 0.0,
                      fmt::format("{}.angular_rad_s2", owner), angular_rad_s2,
                      "must be > 0 (infinite: no limit)");
  }
};

/// A value that moves from `from` toward `to` at `accel` per second, then holds `to`.
struct Ramp {
  double from = 0.0;
  double to = 0.0;
  double accel = 1.0;  ///< > 0; infinite: `to` at once

  /// Seconds until `to` is reached.
  double duration() const noexcept {
    return std::isinf(accel) ? 0.0 : std::fabs(to - from) / accel;
  }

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
    if (t_end <= 0.0) {
      return to * t;  // there already, or at once (an infinite accel would make 0 x inf here)
    }
    const double ramping = std::min(t, t_end);
    const double ramp_part =
        from * ramping + std::copysign(0.5 * accel * ramping * ramping, to - from);
    return ramp_part + (t > t_end ? to * (t - t_end) : 0.0);
  }
};

/// Holds `target` for `dt` seconds starting from the velocity `from`, under `limits`. While the
/// velocity ramps, the time is cut into pieces of at most `substep_s`, and `piece(v, w, h)` is
/// called with each piece's exact mean velocity and length; then once for the rest at `target`.
/// Returns the velocity reached at `dt`.
template <class Piece>
VelocityCommand drive_ramped(const VelocityCommand& from, const VelocityCommand& target,
                             const AccelerationLimits& limits, double dt, double substep_s,
                             Piece&& piece) {
  const Ramp linear{from.linear, target.linear, limits.linear_m_s2};
  const Ramp angular{from.angular, target.angular, limits.angular_rad_s2};
  const double ramp_time = std::min(std::max(linear.duration(), angular.duration()), dt);
  double t = 0.0;
  if (ramp_time > 0.0) {
    const double pieces = std::ceil(ramp_time / substep_s);
    const auto n = static_cast<std::size_t>(std::max(1.0, pieces));
    const double h = ramp_time / static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double t0 = static_cast<double>(i) * h;
      const double t1 = i + 1 == n ? ramp_time : t0 + h;
      piece(linear.mean(t0, t1), angular.mean(t0, t1), t1 - t0);
    }
    t = ramp_time;
  }
  if (dt - t > 0.0) {
    piece(target.linear, target.angular, dt - t);
  }
  return VelocityCommand{linear.value(dt), angular.value(dt)};
}

}  // namespace qrecover
