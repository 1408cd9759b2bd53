// The route of a nav_msgs/Path (a planner's, or any node's): its poses' positions as waypoints
// in the odometry frame, every corner rounded by ~path_corner_radius_m or the largest radius
// that fits (CornerFit::shrink: a planner's dense path), 0 turning in place.
#pragma once

#include <qrecover/geometry/route.hpp>

#include <nav_msgs/Path.h>
#include <ros/ros.h>

#include <optional>
#include <string>

namespace qrecover::magni {

/// The route through `path`'s poses; throws InvalidParameter naming `topic`, the pose and the
/// value when it is not one: a frame other than `frame` (an empty frame counts as it), fewer
/// than 2 distinct points, a point not finite. Points within 1 mm of the one before are
/// dropped (planners repeat them); closed when the last pose's position equals the first's.
Route route_from_path(const nav_msgs::Path& path, double corner_radius_m, const std::string& frame,
                      const std::string& topic);

/// Waits, holding still, for the first nav_msgs/Path on `topic` (relative to `nh`) and returns
/// its route; a warning every 5 s names the topic. None when the node is asked to stop first.
std::optional<Route> wait_for_path_route(ros::NodeHandle& nh, const std::string& topic,
                                         double corner_radius_m, const std::string& frame);

}  // namespace qrecover::magni
