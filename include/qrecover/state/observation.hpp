// What the trainer knows about the robot at one control tick.
#pragma once

#include "qrecover/geometry/path.hpp"
#include "qrecover/geometry/pose.hpp"

#include <cstddef>

namespace qrecover {

struct Observation {
  Pose2D pose;      ///< as reported by the robot (odometry frame)
  PathError error;  ///< pose relative to the path
  /// rad, see CombinedAngle; of the pose predicted through the commands in flight when the
  /// trainer predicts (TrainerParams::predict_latency_s > 0)
  double combined_angle = 0.0;
  /// 1/m, the path's curvature the next command is fed forward with (with_feed_forward): at the
  /// closest point, or at the predicted pose's when the trainer predicts, as combined_angle
  double feed_forward_curvature = 0.0;
  std::size_t previous_action = 0;  ///< action commanded before this tick
};

/// A state index together with the bin of the combined angle it came from. The angle bin is
/// what the recovery guard and the seed's reward look at, whatever else the state encodes.
struct EncodedState {
  std::size_t state = 0;
  std::size_t angle_bin = 0;
};

}  // namespace qrecover
