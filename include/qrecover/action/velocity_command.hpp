// A velocity command, what the trainer sends a robot. SI units: m/s and rad/s.
#pragma once

namespace qrecover {

/// A velocity command: forward speed (m/s) and turn rate (rad/s, > 0 counter-clockwise).
struct VelocityCommand {
  double linear = 0.0;
  double angular = 0.0;

  friend constexpr bool operator==(const VelocityCommand& a, const VelocityCommand& b) noexcept {
    return a.linear == b.linear && a.angular == b.angular;
  }
  friend constexpr bool operator!=(const VelocityCommand& a, const VelocityCommand& b) noexcept {
    return !(a == b);
  }
};

inline constexpr VelocityCommand stop_command{0.0, 0.0};

}  // namespace qrecover
