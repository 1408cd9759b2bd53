// Conversions between qrecover's planar types and ROS messages, through tf2.
#pragma once

#include <geometry_msgs/Quaternion.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

namespace qrecover::magni {

/// The orientation of a planar pose turned `yaw` radians about +z.
inline geometry_msgs::Quaternion yaw_quaternion(double yaw) {
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, yaw);
  return tf2::toMsg(q);
}

}  // namespace qrecover::magni
