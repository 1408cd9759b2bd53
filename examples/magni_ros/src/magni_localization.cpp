// MagniRobotIO in a localizer's frame (~odom_frame map): the localizer's correction
// map -> odom, read from tf on its own (its newest, however old: a correction holds until the
// next), fused with the odometry by the library's PoseFusion. A correction is blended in over
// ~localization_blend_s, so the learner does not read it as a turn of its own; one that stops
// coming (older than ~localization_timeout_s) leaves no pose, and the robot stops.
#include "qrecover_magni/magni_robot_io.hpp"

#include <fmt/format.h>
#include <tf2/exceptions.h>

namespace qrecover::magni {

void MagniRobotIO::refresh_correction() {
  geometry_msgs::TransformStamped t;
  try {
    t = tf_buffer_->lookupTransform(params_.odom_frame, params_.odometry_frame, ros::Time(0));
  } catch (const tf2::TransformException&) {
    return;  // none yet, or it stopped: only the age of the last one counts
  }
  if (t.header.stamp <= correction_after_ || t.header.stamp == correction_.stamp) {
    return;  // from before the last reset, or the one already taken
  }
  PoseSample c = sample_of(t.transform.translation, t.transform.rotation, t.header.stamp);
  c.valid = fusion_->add_correction(c.pose) == FixOutcome::applied;
  correction_ = c;
  if (c.valid && correction_snap_) {
    fusion_->snap();
    correction_snap_ = false;
  }
}

bool MagniRobotIO::correction_fresh() const {
  return correction_.valid && !correction_snap_ &&
         (ros::WallTime::now() - correction_.seen).toSec() <= params_.localization_timeout_s;
}

std::string MagniRobotIO::why_no_correction() const {
  const std::string link = fmt::format("tf {} -> {}", params_.odom_frame, params_.odometry_frame);
  if (!correction_.seen.isZero() && !correction_.valid) {
    return fmt::format("the localizer's correction {} is not finite (x {}, y {}, yaw {})", link,
                       correction_.pose.x, correction_.pose.y, correction_.pose.yaw);
  }
  if (correction_snap_) {
    return fmt::format(
        "no localizer's correction {} yet{} (~odom_frame {} is not the odometry's ~odometry_frame "
        "{}: the pose is the odometry corrected by the localizer)",
        link, correction_after_.isZero() ? "" : " stamped after the reset", params_.odom_frame,
        params_.odometry_frame);
  }
  return fmt::format(
      "the localizer's correction {} is {:.2f} s old, more than ~localization_timeout_s {} s (the "
      "localizer stopped)",
      link, (ros::WallTime::now() - correction_.seen).toSec(), params_.localization_timeout_s);
}

void MagniRobotIO::restart_correction() {
  if (!fusion_) {
    return;
  }
  correction_after_ = ros::Time::now();
  correction_snap_ = true;
}

void MagniRobotIO::step_fusion(const ros::Time& now) {
  if (!fusion_) {
    return;
  }
  if (const std::optional<PoseSample> s = freshest()) {
    fusion_->record(now.toSec(), s->pose);
    fusion_->blend();
  }
}

}  // namespace qrecover::magni
