// A stand-in for a robot's pose sources: /odom and/or tf at 50 Hz of wall time from a thread,
// optionally with its own /clock, each of which a test can pause (a dead or frozen source).
// Include only from C++17 test files (ROS message headers).
#pragma once

#include <qrecover/geometry/pose.hpp>

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <tf2_ros/transform_broadcaster.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <thread>

namespace qrecover_ros_test {

using qrecover::Pose2D;

/// Publishes /odom and/or tf at 50 Hz (wall) from a thread; optionally /clock as well.
class PoseSource {
public:
  PoseSource(ros::NodeHandle& nh, bool odom, bool tf, bool clock = false, double clock_scale = 1)
      : clock_scale_(clock_scale) {
    if (odom) {
      odom_pub_ = nh.advertise<nav_msgs::Odometry>("odom", 10);
    }
    if (tf) {
      tf_ = std::make_unique<tf2_ros::TransformBroadcaster>();
    }
    if (clock) {
      clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
    }
    thread_ = std::thread([this] { loop(); });
  }
  ~PoseSource() {
    quit_ = true;
    thread_.join();
  }
  void set_odom(Pose2D p) {
    const std::lock_guard<std::mutex> lock(mutex_);
    odom_pose_ = p;
  }
  void set_tf(Pose2D p) {
    const std::lock_guard<std::mutex> lock(mutex_);
    tf_pose_ = p;
  }
  void pause_odom(bool paused) { odom_paused_ = paused; }
  void pause_tf(bool paused) { tf_paused_ = paused; }
  void pause_clock(bool paused) { clock_paused_ = paused; }
  double sim_now() const { return sim_now_; }

private:
  static geometry_msgs::Quaternion q_of(double yaw) {
    geometry_msgs::Quaternion q;
    q.z = std::sin(0.5 * yaw);
    q.w = std::cos(0.5 * yaw);
    return q;
  }
  void loop() {
    while (!quit_) {
      if (!clock_paused_) {
        sim_now_ = sim_now_ + 0.02 * clock_scale_;
        if (clock_pub_) {
          rosgraph_msgs::Clock c;
          c.clock = ros::Time(sim_now_);
          clock_pub_.publish(c);
        }
      }
      const ros::Time stamp =
          clock_pub_ ? ros::Time(sim_now_) : ros::Time(ros::WallTime::now().toSec());
      Pose2D o;
      Pose2D t;
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        o = odom_pose_;
        t = tf_pose_;
      }
      if (odom_pub_ && !odom_paused_) {
        nav_msgs::Odometry m;
        m.header.stamp = stamp;
        m.header.frame_id = "odom";
        m.child_frame_id = "base_footprint";
        m.pose.pose.position.x = o.x;
        m.pose.pose.position.y = o.y;
        m.pose.pose.orientation = q_of(o.yaw);
        odom_pub_.publish(m);
      }
      if (tf_ && !tf_paused_) {
        geometry_msgs::TransformStamped m;
        m.header.stamp = stamp;
        m.header.frame_id = "odom";
        m.child_frame_id = "base_footprint";
        m.transform.translation.x = t.x;
        m.transform.translation.y = t.y;
        m.transform.rotation = q_of(t.yaw);
        tf_->sendTransform(m);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  ros::Publisher odom_pub_;
  ros::Publisher clock_pub_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_;
  std::mutex mutex_;
  Pose2D odom_pose_{1.0, 2.0, 0.5};
  Pose2D tf_pose_{1.0, 2.0, 0.5};
  double clock_scale_;
  std::atomic<double> sim_now_{1000.0};
  std::atomic<bool> quit_{false};
  std::atomic<bool> odom_paused_{false};
  std::atomic<bool> tf_paused_{false};
  std::atomic<bool> clock_paused_{false};
  std::thread thread_;
};

}  // namespace qrecover_ros_test
