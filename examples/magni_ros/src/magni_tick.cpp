// MagniRobotIO's schedule: control ticks of ROS time, and the watch on a ROS clock that stands
// still (a silent or frozen /clock must not keep the last command alive).
#include "qrecover_magni/magni_robot_io.hpp"

namespace qrecover::magni {

void MagniRobotIO::restart_schedule() {
  last_now_ = ros::Time::now();
  clock_moved_ = ros::WallTime::now();
  next_tick_ = last_now_ + ros::Duration(params_.control_period_s);
}

void MagniRobotIO::watch_clock(const ros::Time& now, const ros::WallTime& wall) {
  if (now != last_now_) {
    clock_moved_ = wall;
    if (clock_stopped_) {
      ROS_WARN("qrecover: ROS time moves again after %.2f s of wall time; resuming",
               (wall - clock_stopped_at_).toSec());
      clock_stopped_ = false;
    }
    return;
  }
  // No tick can come while ROS time stands still (a sim clock that is silent or frozen), so a
  // fresh pose must not keep the last command alive: the robot would drive on unattended.
  if (!clock_stopped_ && (wall - clock_moved_).toSec() > params_.stale_timeout_s) {
    clock_stopped_ = true;
    clock_stopped_at_ = wall;
    publish(stop_command);
    ROS_WARN(
        "qrecover: ROS time has not moved for %.2f s of wall time (%s): zero velocity, "
        "waiting for the clock",
        (wall - clock_moved_).toSec(),
        ros::Time::isSimTime() ? "/use_sim_time is true and /clock is silent or frozen"
                               : "the system clock stands still");
  }
}

bool MagniRobotIO::wait_for_tick() {
  const ros::WallTime wait_start = ros::WallTime::now();
  const ros::WallDuration poll(params_.poll_period_s);
  ros::WallTime last_zero{};
  for (;;) {
    check_cross_talk();
    if (!ok()) {
      publish(stop_command);
      return false;
    }
    ros::spinOnce();
    const bool fresh = pose_fresh();
    const ros::WallTime wall = ros::WallTime::now();
    const ros::Time now = ros::Time::now();
    if (now < last_now_) {  // time jumped back (simulator restarted): start a new schedule
      restart_schedule();
      break;
    }
    watch_clock(now, wall);
    last_now_ = now;
    if (had_pose_ && !fresh) {
      ROS_WARN("qrecover: %s: zero velocity", why_no_pose().c_str());
    }
    had_pose_ = fresh;
    if ((!fresh || clock_stopped_) && (last_sent_ != stop_command || last_zero.isZero() ||
                                       (wall - last_zero).toSec() >= params_.control_period_s)) {
      publish(stop_command);  // the safety stop: do not wait for the tick to say so
      last_zero = wall;
    }
    if (now >= next_tick_) {
      break;
    }
    // A stopped clock must not freeze the robot's safety: give the trainer a stale tick.
    if (!fresh && (wall - wait_start).toSec() >= params_.control_period_s) {
      break;
    }
    poll.sleep();
  }
  next_tick_ += ros::Duration(params_.control_period_s);
  if (next_tick_ < last_now_) {  // fell behind (slow host or stale wait): do not burst
    next_tick_ = last_now_ + ros::Duration(params_.control_period_s);
  }
  last_tick_wall_ = ros::WallTime::now();
  step_fusion(last_now_);
  return true;
}

}  // namespace qrecover::magni
