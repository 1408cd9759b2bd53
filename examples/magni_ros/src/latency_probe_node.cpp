// qrecover_latency_probe: measures how late the robot acts on a turn command and how fast its
// turn rate then ramps, for the learner's ~latency_s and ~angular_accel_deg_s2. From standstill
// it commands turn-rate steps on the spot (alternating in sign, so the robot turns back) and fits,
// in /odom's own stamps, the dead time and the ramp of the odometry's turn rate
// (qrecover_magni/latency_probe.hpp); it prints the median and spread of both over ~steps steps
// and the pair to configure. It moves only with ~floor_is_clear true, and leaves zero velocity on
// every way out.
#include "qrecover_magni/latency_probe.hpp"
#include "qrecover_magni/node_main.hpp"
#include "qrecover_magni/ros_params.hpp"

#include <fmt/format.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <tf2/utils.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>

namespace {

using namespace qrecover;
namespace magni = qrecover::magni;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int /*sig*/) { g_stop = 1; }

struct ProbeNodeParams {
  magni::LatencyProbeParams probe;
  bool floor_is_clear = false;
  std::string odom_topic = "odom";
  std::string cmd_vel_topic = "cmd_vel";
  double stale_timeout_s = 0.25;  ///< wall-clock time without odometry that stops the probe
  double start_timeout_s = 10.0;  ///< wall-clock wait for odometry and a /cmd_vel subscriber
};

ProbeNodeParams read_params(const ros::NodeHandle& pnh) {
  ProbeNodeParams p;
  p.floor_is_clear = magni::param_or<bool>(pnh, "floor_is_clear", false);
  magni::LatencyProbeParams& q = p.probe;
  q.steps = magni::count_param(pnh, "steps", q.steps, 1, 1000);
  q.max_steps = magni::count_param(pnh, "max_steps", std::max(q.max_steps, q.steps), 1, 1000);
  q.target_interval_s = magni::positive_param(pnh, "target_interval_s", q.target_interval_s, 1.0);
  q.turn_rate_rad_s = magni::positive_param(pnh, "turn_rate_rad_s", q.turn_rate_rad_s, 2.0);
  q.settle_s = magni::positive_param(pnh, "settle_s", q.settle_s, 60.0);
  q.hold_s = magni::positive_param(pnh, "hold_s", q.hold_s, 60.0);
  q.validate();
  p.odom_topic = magni::param_or<std::string>(pnh, "odom_topic", p.odom_topic);
  p.cmd_vel_topic = magni::param_or<std::string>(pnh, "cmd_vel_topic", p.cmd_vel_topic);
  p.stale_timeout_s = magni::positive_param(pnh, "stale_timeout_s", p.stale_timeout_s, 10.0);
  p.start_timeout_s = magni::positive_param(pnh, "start_timeout_s", p.start_timeout_s, 600.0);
  return p;
}

/// Publishes the probe's turn rate on every odometry reading, and zero when it goes (every way
/// out of run(): done, a signal, stale odometry, an exception).
class ProbeNode {
public:
  ProbeNode(ros::NodeHandle& nh, const ProbeNodeParams& p) : params_(p), probe_(p.probe) {
    cmd_pub_ = nh.advertise<geometry_msgs::Twist>(p.cmd_vel_topic, 10);
    odom_sub_ = nh.subscribe(p.odom_topic, 50, &ProbeNode::on_odom, this,
                             ros::TransportHints().tcpNoDelay());
  }
  ProbeNode(const ProbeNode&) = delete;
  ProbeNode& operator=(const ProbeNode&) = delete;
  ~ProbeNode() { stop_and_flush(); }

  /// Returns the process status: 0 measured, 1 no step gave a latency, 3 odometry lost or never
  /// came, 130 stopped by a signal.
  int run() {
    const ros::WallTime start = ros::WallTime::now();
    while (!g_stop && ros::ok() && (!last_seen_ || cmd_pub_.getNumSubscribers() == 0)) {
      if ((ros::WallTime::now() - start).toSec() > params_.start_timeout_s) {
        ROS_ERROR("qrecover_latency_probe: after %.0f s: %s", params_.start_timeout_s,
                  last_seen_ ? ("nothing subscribes " + cmd_vel_name()).c_str()
                             : ("no odometry on " + odom_name()).c_str());
        return 3;
      }
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.01));
    }
    started_ = true;
    ROS_INFO(
        "qrecover_latency_probe: %zu to %zu steps (more while the dead time is unsure by more "
        "than %.3f s) of %.2f rad/s on %s, still %.1f s before each, %.1f s each",
        params_.probe.steps, params_.probe.max_steps, params_.probe.target_interval_s,
        params_.probe.turn_rate_rad_s, cmd_vel_name().c_str(), params_.probe.settle_s,
        params_.probe.hold_s);
    while (!g_stop && ros::ok() && !probe_.done()) {
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.005));
      if ((ros::WallTime::now() - *last_seen_).toSec() > params_.stale_timeout_s) {
        stop_and_flush();
        ROS_ERROR("qrecover_latency_probe: no odometry on %s for %.2f s: stopped",
                  odom_name().c_str(), params_.stale_timeout_s);
        return 3;
      }
    }
    stop_and_flush();
    if (!probe_.done()) {
      ROS_WARN("qrecover_latency_probe: stopped on request after %zu steps", probe_.steps_done());
      return 130;
    }
    return report();
  }

private:
  std::string odom_name() const { return odom_sub_.getTopic(); }
  std::string cmd_vel_name() const { return cmd_pub_.getTopic(); }

  void on_odom(const nav_msgs::Odometry::ConstPtr& m) {
    last_seen_ = ros::WallTime::now();
    if (!started_ || stopped_) {
      return;
    }
    const double yaw = tf2::getYaw(m->pose.pose.orientation);
    if (!std::isfinite(yaw)) {
      return;  // a bad reading: the stale check stops the probe if no good one follows
    }
    const std::size_t before = probe_.steps_done();
    publish(probe_.on_odometry(m->header.stamp.toSec(), yaw));
    if (probe_.steps_done() != before) {
      log_step();
      // The step's analysis is not silence of /odom: its readings wait in the queue meanwhile.
      last_seen_ = ros::WallTime::now();
    }
  }

  /// The step's own fit; the report's are fitted again with the run's jump.
  void log_step() const {
    const magni::StepResponse& r = probe_.steps().back().free_fit;
    if (r.latency_s) {
      const std::string ramp =
          r.ramp_s_per_rad_s > 0.0
              ? fmt::format("ramp {:.0f} deg/s^2 over {} readings", rad_to_deg(r.accel_rad_s2()),
                            r.ramp_readings)
              : fmt::format("no ramp resolved ({} readings within it)", r.ramp_readings);
      ROS_INFO(
          "qrecover_latency_probe: step %zu (%zu to %zu): dead time %.3f s, %s, jump %.3f "
          "rad/s (turn rate %.3f -> %.3f rad/s)",
          probe_.steps_done(), params_.probe.steps, params_.probe.max_steps, *r.latency_s,
          ramp.c_str(), r.jump_rad_s, r.baseline_rad_s, r.settled_rad_s);
    } else {
      ROS_WARN("qrecover_latency_probe: step %zu: %s", probe_.steps_done(), r.problem.c_str());
    }
  }

  void publish(double angular) {
    geometry_msgs::Twist t;
    t.angular.z = angular;
    cmd_pub_.publish(t);
  }

  /// Zero velocity, repeated for 0.2 s: the transport writes from roscpp's own thread.
  void stop_and_flush() {
    if (stopped_) {
      return;
    }
    stopped_ = true;
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(0.2);
    do {
      publish(0.0);
      ros::WallDuration(0.05).sleep();
    } while (ros::WallTime::now() < end);
  }

  int report() const {
    const magni::LatencyReport r = probe_.report();
    if (r.measured == 0) {
      std::fprintf(stderr, "qrecover_latency_probe: no step gave a latency (%zu steps)\n", r.steps);
      return 1;
    }
    const magni::Spread& l = r.latency_s;
    const magni::Spread& ramp = r.ramp_s_per_rad_s;
    // Acceleration is 1 / ramp time: its quartiles are the ramp's, swapped.
    const auto accel = [](double ramp_s_per_rad_s) {
      return ramp_s_per_rad_s > 0.0 ? fmt::format("{:.0f}", rad_to_deg(1.0 / ramp_s_per_rad_s))
                                    : std::string("no limit");
    };
    const std::string accel_line =
        r.limit_measured()
            ? fmt::format(
                  "angular acceleration median {} deg/s^2, quartiles {} .. {}, range {} .. "
                  "{} ({} of {} steps resolved a ramp)",
                  accel(ramp.median), accel(ramp.q75), accel(ramp.q25), accel(ramp.max),
                  accel(ramp.min), r.limited, r.measured)
            : fmt::format(
                  "angular acceleration: no limit measured (the ramp was too fast to "
                  "resolve at this odometry rate in {} of {} steps)",
                  r.measured - r.limited, r.measured);
    const double latency = r.recommended_latency_s();
    const double accel_deg = r.recommended_angular_accel_deg_s2();
    const std::string text = fmt::format(
        "qrecover latency probe: {} of {} steps measured: dead time median {:.3f} s, quartiles "
        "{:.3f} .. {:.3f} s, range {:.3f} .. {:.3f} s; {}\n"
        "configure the learner with latency_s:={:.3f} angular_accel_deg_s2:={:.0f} (rosrun: "
        "_latency_s:={:.3f} _angular_accel_deg_s2:={:.0f}){}\n"
        "confidence: the median dead time lies in {:.3f} .. {:.3f} s (95 %, over {} steps){}{}",
        r.measured, r.steps, l.median, l.q25, l.q75, l.min, l.max, accel_line, latency, accel_deg,
        latency, accel_deg, r.limit_measured() ? "" : "; 0 is the learner's \"no limit known\"",
        r.latency_interval_s.lo, r.latency_interval_s.hi, r.measured,
        r.latency_interval_s.half_width() <= params_.probe.target_interval_s
            ? ""
            : fmt::format(": wider than +-{:.3f} s after max_steps; run it again with more "
                          "steps (max_steps) or a larger turn_rate_rad_s",
                          params_.probe.target_interval_s),
        probe_.jump_rad_s()
            ? fmt::format("; every step fitted with the steps' mean jump at the onset, {:.3f} "
                          "rad/s",
                          *probe_.jump_rad_s())
            : std::string());
    ROS_INFO("%s", text.c_str());
    std::printf("%s\n", text.c_str());
    std::fflush(stdout);
    return 0;
  }

  ProbeNodeParams params_;
  magni::LatencyProbe probe_;
  ros::Publisher cmd_pub_;
  ros::Subscriber odom_sub_;
  std::optional<ros::WallTime> last_seen_;
  bool started_ = false;
  bool stopped_ = false;
};

int run_node() {
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  const ProbeNodeParams p = read_params(pnh);
  if (!p.floor_is_clear) {
    magni::throw_bad_param(
        pnh, "floor_is_clear", p.floor_is_clear ? "true" : "false",
        fmt::format("the probe turns the robot on the spot at {:.2f} rad/s, {:.0f} degrees each "
                    "way: clear the floor around it, keep the e-stop in reach, then set it true "
                    "(roslaunch: floor_is_clear:=true; rosrun: _floor_is_clear:=true)",
                    p.probe.turn_rate_rad_s, rad_to_deg(p.probe.turn_rate_rad_s * p.probe.hold_s)));
  }
  ProbeNode node(nh, p);
  return node.run();
}

}  // namespace

int main(int argc, char** argv) {
  magni::init_node(argc, argv, "qrecover_latency_probe", on_signal);
  const int status = magni::run_reporting_errors("qrecover_latency_probe", run_node);
  if (status == 0) {
    magni::end_parent_launch([] { return g_stop != 0; });
  }
  ros::shutdown();
  return status;
}
