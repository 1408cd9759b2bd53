// The Magni when nothing is told: what a learner that handles latency assumes of the robot, and
// what the fake Magni is (healthy otherwise). One place, so that the two agree: a learner told a
// latency the robot does not have predicts commands in flight that are not (docs/magni.md, "What
// a wrong latency_s costs").
#pragma once

#include <qrecover/robot/command_latency.hpp>
#include <qrecover_sim/diff_drive.hpp>

namespace qrecover::magni {

/// The simulator's realistic Magni's command latency (s).
inline constexpr double default_latency_s = 0.2;

/// The Magni controller's acceleration limits (magni_bringup's default_robot.yaml), as the
/// simulator's DiffDriveParams has them.
inline AccelerationLimits default_acceleration() noexcept {
  sim::DiffDriveParams base;
  base.acceleration_limits = true;
  return base.acceleration();
}

}  // namespace qrecover::magni
