// An absolute pose measured against the world (a localizer's fix), stamped when it was taken.
#pragma once

#include "qrecover/geometry/pose.hpp"

namespace qrecover {

/// Where a localizer saw the robot, in the frame the path is given in (ROS's `map`), at
/// `stamp_s` on the robot's clock; it may arrive later than that.
struct PoseFix {
  double stamp_s = 0.0;
  Pose2D pose{};
};

}  // namespace qrecover
