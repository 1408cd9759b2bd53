// MagniRobotIO between episodes: the resets (shuttle, service, operator), the waits for a fresh
// pose that hold the robot still, and the final stop (also of a node that has no MagniRobotIO).
#include "qrecover_magni/magni_robot_io.hpp"

#include <ros/master.h>
#include <std_srvs/Empty.h>

#include <algorithm>
#include <cstddef>

namespace qrecover::magni {

bool MagniRobotIO::idle_wall(double seconds) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  ros::WallTime last_zero{};
  while (ros::WallTime::now() < end) {
    if (!ok()) {
      return false;
    }
    ros::spinOnce();
    if (last_zero.isZero() || (ros::WallTime::now() - last_zero).toSec() >= 0.1) {
      publish(stop_command);
      last_zero = ros::WallTime::now();
    }
    ros::WallDuration(params_.poll_period_s).sleep();
  }
  return ok();
}

bool MagniRobotIO::wait_for_fresh_pose() {
  ros::WallTime warned = ros::WallTime::now();
  while (ok()) {
    if (pose_fresh()) {
      return true;
    }
    if ((ros::WallTime::now() - warned).toSec() > 5.0) {
      ROS_WARN("qrecover: %s; holding still", why_no_pose().c_str());
      warned = ros::WallTime::now();
    }
    if (!idle_wall(0.02)) {
      return false;
    }
  }
  return false;
}

bool MagniRobotIO::reset_by_service() {
  ros::WallTime warned = ros::WallTime::now();
  while (ok()) {
    std_srvs::Empty srv;
    if (ros::service::exists(params_.reset_service, false) &&
        ros::service::call(params_.reset_service, srv)) {
      break;
    }
    if ((ros::WallTime::now() - warned).toSec() > 5.0) {
      ROS_WARN("qrecover: reset service %s not available; holding still",
               params_.reset_service.c_str());
      warned = ros::WallTime::now();
    }
    if (!idle_wall(0.1)) {
      return false;
    }
  }
  restart_correction();  // the localizer's correction from before the reset is void
  // Let the reset reach the odometry before the first observation.
  if (!idle_wall(std::max(0.05, 2.0 * params_.poll_period_s))) {
    return false;
  }
  path_ = StraightLine::from_pose(params_.service_path);
  return wait_for_fresh_pose();
}

bool MagniRobotIO::reset_by_operator() {
  start_requested_ = false;
  ROS_INFO("qrecover: place the robot and call %s to start episode %zu",
           start_server_.getService().c_str(), episodes_begun_);
  while (!start_requested_) {
    if (!idle_wall(0.05)) {
      return false;
    }
  }
  restart_correction();  // a robot placed by hand: the localizer must find it again
  if (!wait_for_fresh_pose()) {
    return false;
  }
  path_ = StraightLine::from_pose(*pose());
  return true;
}

bool MagniRobotIO::reset_by_shuttle(const EpisodeStart& /*start*/) {
  if (!wait_for_fresh_pose()) {
    return false;
  }
  if (!have_path_) {
    path_ = StraightLine::from_pose(*pose());
    return true;
  }
  // Come to rest, then turn on the spot to face back along the line (the library's turn: it
  // closes under a bias, does not overshoot through the latency, and holds the robot where it
  // rested), then drive it the other way.
  driving_ = true;
  phase_ = "during the shuttle's turn between episodes";
  shuttle_turn_.begin_held_on(heading_back(path_), path_);
  restart_schedule();
  const ros::Time deadline = ros::Time::now() + ros::Duration(params_.shuttle_turn_timeout_s);
  while (!shuttle_turn_.done()) {
    const std::optional<Pose2D> p = pose();
    if (!p) {
      if (!wait_for_fresh_pose()) {
        return false;
      }
      continue;
    }
    if (ros::Time::now() > deadline) {  // the turn's own timeout counts only driven periods
      break;
    }
    command(shuttle_turn_.step(*p));
    if (!wait_for_tick()) {
      return false;
    }
  }
  if (shuttle_turn_.status() != TurnStatus::arrived) {
    ROS_WARN("qrecover: shuttle turn did not finish in %.0f s; starting from here",
             params_.shuttle_turn_timeout_s);
  }
  // A turn ends at rest (TurnInPlace); one cut short by the deadline comes to rest here.
  if (!shuttle_turn_.done() && !idle_wall(0.3)) {
    return false;
  }
  path_ = line_back(path_, *pose());
  return true;
}

bool MagniRobotIO::begin_episode(const EpisodeStart& start) {
  driving_ = false;  // between episodes anyone may move the robot (an operator's teleop)
  phase_ = "between episodes";
  publish(stop_command);
  if (!wait_for_fresh_pose()) {
    return false;
  }
  bool ready = false;
  // A service reset moves the robot, and so may the operator placing it: the watch restarts
  // from the episode's first pose. The shuttle's robot moves only under this node.
  jump_watch_on_ = params_.reset == EpisodeReset::shuttle;
  switch (params_.reset) {
    case EpisodeReset::service:
      ready = reset_by_service();
      break;
    case EpisodeReset::operator_:
      ready = reset_by_operator();
      break;
    case EpisodeReset::shuttle:
      ready = reset_by_shuttle(start);
      break;
  }
  if (!ready) {
    publish(stop_command);
    return false;
  }
  have_path_ = true;
  driving_ = true;
  if (!jump_watch_on_) {
    jump_watch_on_ = true;
    watched_[0].reset();
    watched_[1].reset();
  }
  ++episodes_begun_;
  phase_ = "during an episode";
  restart_schedule();
  last_tick_wall_ = ros::WallTime::now();
  return true;
}

void MagniRobotIO::continue_episode(const EpisodeStart& /*start*/) {
  ++episodes_begun_;
  phase_ = "during an episode";
}

void MagniRobotIO::stop_and_flush() {
  publish(stop_command);
  // The transport writes from roscpp's own thread: give it time to send the zero.
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(0.2);
  while (ros::WallTime::now() < end) {
    publish(stop_command);
    ros::WallDuration(0.05).sleep();
  }
}

namespace {

/// The nodes the master lists as publishers (`side` 0) or subscribers (1) of `topic`.
std::vector<std::string> nodes_on(const std::string& topic, int side) {
  XmlRpc::XmlRpcValue args;
  XmlRpc::XmlRpcValue result;
  XmlRpc::XmlRpcValue payload;
  args[0] = ros::this_node::getName();
  std::vector<std::string> nodes;
  if (!ros::master::execute("getSystemState", args, result, payload, false) ||
      payload.getType() != XmlRpc::XmlRpcValue::TypeArray || payload.size() < 2) {
    return nodes;
  }
  XmlRpc::XmlRpcValue& entries = payload[side];
  for (int i = 0; i < entries.size(); ++i) {
    if (static_cast<std::string>(entries[i][0]) != topic) {
      continue;
    }
    for (int j = 0; j < entries[i][1].size(); ++j) {
      nodes.push_back(static_cast<std::string>(entries[i][1][j]));
    }
  }
  return nodes;
}

}  // namespace

void send_exit_zero(const ros::NodeHandle& nh, const std::string& cmd_vel_topic) {
  if (!ros::ok()) {
    return;
  }
  const std::string topic = nh.resolveName(cmd_vel_topic);
  const std::string self = ros::this_node::getName();
  const std::vector<std::string> publishers = nodes_on(topic, 0);
  if (std::any_of(publishers.begin(), publishers.end(),
                  [&](const std::string& node) { return node != self; })) {
    return;  // another node drives the robot: a zero from here would stop it
  }
  const std::size_t subscribers = nodes_on(topic, 1).size();
  ros::NodeHandle handle(nh);
  // Latched: a subscriber that connects late still gets the zero.
  ros::Publisher pub = handle.advertise<geometry_msgs::Twist>(topic, 1, true);
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(2.0);
  while (pub.getNumSubscribers() < subscribers && ros::WallTime::now() < end) {
    ros::WallDuration(0.01).sleep();
  }
  const geometry_msgs::Twist zero;
  pub.publish(zero);
  ros::WallDuration(0.3).sleep();  // the transport writes from roscpp's own thread
}

}  // namespace qrecover::magni
