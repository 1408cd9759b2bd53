// The path's feed-forward: on a path that curves, driving it needs the turn rate v * curvature
// before any correction. Learned and tuned turn rates are corrections on top of it, so a table
// learned on a line means the same on an arc (the trainer's commands and the simulator's PI
// baseline add it here).
#pragma once

#include "qrecover/action/velocity_command.hpp"

namespace qrecover {

/// `command` with the turn rate a path of `curvature` (1/m, > 0 turns left) needs at its speed
/// added. A straight path (curvature exactly 0) leaves the command untouched, bit for bit.
constexpr VelocityCommand with_feed_forward(const VelocityCommand& command,
                                            double curvature) noexcept {
  if (curvature == 0.0) {
    return command;
  }
  return {command.linear, command.angular + command.linear * curvature};
}

}  // namespace qrecover
