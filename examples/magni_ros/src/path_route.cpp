#include "path_route.hpp"

#include "qrecover_magni/magni_robot_io.hpp"

#include <qrecover/error.hpp>

#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <vector>

namespace qrecover::magni {

Route route_from_path(const nav_msgs::Path& path, double corner_radius_m, const std::string& frame,
                      const std::string& topic) {
  const auto refuse = [&](const std::string& what) -> InvalidParameter {
    return InvalidParameter(fmt::format("the nav_msgs/Path on {}: {}", topic, what));
  };
  if (!path.header.frame_id.empty() && path.header.frame_id != frame) {
    throw refuse(fmt::format("is in frame '{}'; the node drives in '{}' (~odom_frame)",
                             path.header.frame_id, frame));
  }
  std::vector<RouteWaypoint> waypoints;
  std::vector<std::size_t> pose_of;  // the message's index of each waypoint
  for (std::size_t i = 0; i < path.poses.size(); ++i) {
    const geometry_msgs::Point& at = path.poses[i].pose.position;
    const Point2D p{at.x, at.y};
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
      throw refuse(fmt::format("pose {} is at ({}, {}): must be finite", i, p.x, p.y));
    }
    if (!waypoints.empty() && std::hypot(p.x - waypoints.back().point.x,
                                         p.y - waypoints.back().point.y) < Route::min_segment_m) {
      continue;
    }
    waypoints.push_back({p, corner_radius_m});
    pose_of.push_back(i);
  }
  if (waypoints.size() < 2) {
    throw refuse(fmt::format("{} pose(s), {} distinct: a route needs at least 2 points",
                             path.poses.size(), waypoints.size()));
  }
  const bool closed = waypoints.size() > 2 &&
                      waypoints.front().point.x == waypoints.back().point.x &&
                      waypoints.front().point.y == waypoints.back().point.y;
  if (!closed) {  // an open route's ends have no corner
    waypoints.front().corner_radius_m = 0.0;
    waypoints.back().corner_radius_m = 0.0;
  }
  try {
    return Route::from_waypoints(waypoints, CornerFit::shrink);
  } catch (const RouteWaypointError& e) {
    throw refuse(fmt::format("pose {}: {}", pose_of[e.index()], e.cause()));
  }
}

std::optional<Route> wait_for_path_route(ros::NodeHandle& nh, const std::string& topic,
                                         double corner_radius_m, const std::string& frame) {
  nav_msgs::Path::ConstPtr received;
  ros::Subscriber sub = nh.subscribe<nav_msgs::Path>(
      topic, 1, [&received](const nav_msgs::Path::ConstPtr& msg) { received = msg; });
  const std::string resolved = nh.resolveName(topic);
  ROS_INFO("qrecover: waiting for the route, a nav_msgs/Path on %s", resolved.c_str());
  ros::WallTime warned = ros::WallTime::now();
  while (!received) {
    if (!MagniRobotIO::ok()) {
      return std::nullopt;
    }
    ros::spinOnce();
    if ((ros::WallTime::now() - warned).toSec() > 5.0) {
      ROS_WARN("qrecover: no nav_msgs/Path on %s yet; holding still", resolved.c_str());
      warned = ros::WallTime::now();
    }
    ros::WallDuration(0.02).sleep();
  }
  Route route = route_from_path(*received, corner_radius_m, frame, resolved);
  ROS_INFO("qrecover: the route from %s: %zu poses, %.2f m, %s", resolved.c_str(),
           received->poses.size(), route.length(), route.closed() ? "closed" : "open");
  return route;
}

}  // namespace qrecover::magni
