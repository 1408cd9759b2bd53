// Conversions between qrecover's planar types and ROS messages, through tf2.
#pragma once

#include <geometry_msgs/Quaternion.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include <cmath>
#include <limits>

namespace qrecover::magni {

/// The orientation of a planar pose turned `yaw` radians about +z.
inline geometry_msgs::Quaternion yaw_quaternion(double yaw) {
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, yaw);
  return tf2::toMsg(q);
}

/// The yaw about +z of the quaternion (x, y, z, w); NaN when it is not finite or is zero.
inline double yaw_of(double x, double y, double z, double w) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || !std::isfinite(w) ||
      x * x + y * y + z * z + w * w <= 1e-12) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

}  // namespace qrecover::magni
