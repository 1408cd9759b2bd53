// qrecover_fake_magni: the simulator's damaged Magni as a ROS node.
//
// Subscribes /cmd_vel (a command older than ~cmd_timeout_s of simulated time is dropped, as
// the Magni's motor node does), publishes /odom at ~rate_hz and the tf odom -> base_footprint,
// offers ~reset (std_srvs/Empty). With /use_sim_time it owns the clock: it publishes /clock,
// ~time_scale times faster than the wall clock. ~change_after_m changes the damage once the robot
// has driven that far (re-adaptation). ~route (a route name or file, as the learner's) starts
// the robot at the route's start and measures its true pose from the route. ~localization_hz
// publishes a localizer's map -> odom correction on tf, computed from the truth as AMCL computes
// it from its estimate: the fix (truth plus noise) times the inverse of the odometry at the fix's
// time, stamped then and sent ~localization_latency_s later (docs/magni.md).
#include <qrecover_sim/scenario.hpp>
#include <qrecover_sim/sim_robot.hpp>

#include "qrecover_magni/magni_defaults.hpp"
#include "qrecover_magni/node_main.hpp"
#include "qrecover_magni/ros_conversions.hpp"
#include "qrecover_magni/ros_params.hpp"

#include <qrecover/error.hpp>
#include <qrecover/geometry/angles.hpp>
#include <qrecover/io/route_file.hpp>

#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <std_srvs/Empty.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <deque>
#include <exception>
#include <optional>
#include <string>

namespace {

using qrecover::deg_to_rad;
using qrecover::Pose2D;
using qrecover::VelocityCommand;
namespace magni = qrecover::magni;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int /*sig*/) { g_stop = 1; }

/// A damage change after the robot has driven `after_m` metres in all (the simulator's
/// --change-at-episode counts episodes, which the fake does not see).
struct FakeChange {
  double after_m = 0.0;
  qrecover::sim::DamageParams damage;
};

struct FakeParams {
  qrecover::sim::SimParams sim;
  std::optional<FakeChange> change;
  double rate_hz = 50.0;
  double time_scale = 1.0;
  double cmd_timeout_s = 0.25;
  bool sim_clock = false;
  std::string odom_frame = "odom";
  std::string base_frame = "base_footprint";
  std::string base_link_frame = "base_link";
  bool publish_tf = true;
  std::optional<qrecover::Route> route;
  /// The localizer's map -> odom correction, when localization_hz > 0.
  std::optional<qrecover::sim::LocalizationParams> localization;
  std::uint64_t localization_seed = 0;
  std::string map_frame = "map";
  double localization_stop_after_m = 0.0;  ///< true distance driven; 0: never stops
};

/// The scenario fields the fake Magni has (a ~param in qrecover_sim/scenario.hpp's table), read
/// with the table's bounds. Unset, a field keeps its value in `s`.
template <class Skip>
void read_scenario_fields(const ros::NodeHandle& pnh, qrecover::sim::Scenario& s, Skip&& skip) {
  qrecover::sim::for_each_scenario_field([&](const auto& f) {
    if (f.name.param != nullptr && !skip(f)) {
      f.of(s) = magni::field_param(pnh, f, f.of(s));
    }
  });
}

/// ~change_after_m with the damage after it (each the damage before when not given); either
/// without the other is refused, as qrecover-sim refuses its flags.
std::optional<FakeChange> read_change(const ros::NodeHandle& pnh, qrecover::sim::Scenario& s) {
  const auto given = [&pnh](const auto& f) { return pnh.hasParam(f.name.param); };
  const bool trigger = pnh.hasParam("change_after_m");
  qrecover::sim::check_change(
      trigger, pnh.resolveName("change_after_m"), given,
      [&pnh](const auto& n) { return pnh.resolveName(n.param); },
      [&pnh](const std::string& name, const std::string& rule) {
        magni::throw_bad_param(pnh, name, magni::detail::describe(pnh, name), rule);
      });
  if (!trigger) {
    return std::nullopt;
  }
  FakeChange c;
  c.after_m = magni::positive_param(pnh, "change_after_m", 1.0, 1e6);
  qrecover::sim::complete_change(s, given);
  read_scenario_fields(pnh, s, [](const auto& f) { return f.before == nullptr; });
  c.damage = s.damage_after();
  return c;
}

/// The localizer's parameters (the scenario's localization fields, read with the rest), its frame
/// and when it stops; a localization field without localization_hz above 0 is refused.
void read_localization(const ros::NodeHandle& pnh, const qrecover::sim::Scenario& s,
                       FakeParams& f) {
  const bool stop_given = pnh.hasParam("localization_stop_after_m");
  qrecover::sim::check_localization_given(
      s,
      [&pnh](const auto& field) {
        return field.name.param != nullptr && pnh.hasParam(field.name.param);
      },
      [&pnh](const auto& n) { return pnh.resolveName(n.param); },
      [&pnh](const std::string& name, const std::string& rule) {
        magni::throw_bad_param(pnh, name, magni::detail::describe(pnh, name), rule);
      });
  f.map_frame = magni::param_or<std::string>(pnh, "map_frame", f.map_frame);
  if (!s.localized()) {
    if (stop_given) {
      magni::throw_bad_param(pnh, "localization_stop_after_m",
                             magni::detail::describe(pnh, "localization_stop_after_m"),
                             "needs localization_hz above 0");
    }
    return;
  }
  if (f.map_frame.empty() || f.map_frame == f.odom_frame) {
    magni::throw_bad_param(pnh, "map_frame", f.map_frame,
                           fmt::format("must be a frame other than odom_frame ({})", f.odom_frame));
  }
  f.localization = s.localization();
  f.localization_seed =
      qrecover::sim::derive_seed(f.sim.seed, 0, qrecover::sim::localization_stream);
  f.localization_stop_after_m =
      magni::number_param(pnh, "localization_stop_after_m", 0.0, 0.0, 1e6);
}

FakeParams read_params(const ros::NodeHandle& pnh) {
  FakeParams f;
  f.rate_hz = magni::positive_param(pnh, "rate_hz", f.rate_hz, 1000.0);
  f.time_scale = magni::positive_param(pnh, "time_scale", f.time_scale, 100.0);
  f.cmd_timeout_s = magni::positive_param(pnh, "cmd_timeout_s", f.cmd_timeout_s, 10.0);
  f.sim_clock = ros::param::param<bool>("/use_sim_time", false);
  if (!f.sim_clock && f.time_scale != 1.0) {
    magni::throw_bad_param(pnh, "time_scale", fmt::format("{}", f.time_scale),
                           "needs /use_sim_time true (only a simulated clock can run faster)");
  }
  f.odom_frame = magni::param_or<std::string>(pnh, "odom_frame", f.odom_frame);
  f.base_frame = magni::param_or<std::string>(pnh, "base_frame", f.base_frame);
  f.base_link_frame = magni::param_or<std::string>(pnh, "base_link_frame", f.base_link_frame);
  f.publish_tf = magni::param_or<bool>(pnh, "publish_tf", f.publish_tf);

  qrecover::sim::Scenario scenario;
  // A healthy Magni unless told (sim_learn.launch gives a bias of -10 deg/s): the latency and
  // the acceleration limits a learner not told them assumes.
  scenario.bias_deg_s = 0.0;
  scenario.latency_s = magni::default_latency_s;
  scenario.magni_limits = true;
  read_scenario_fields(pnh, scenario, [](const auto& f) { return f.before != nullptr; });
  qrecover::sim::SimParams& s = f.sim;
  s.period_s = 1.0 / f.rate_hz;  // one physics step per odometry message
  scenario.apply_to(s);
  const std::string route = magni::param_or<std::string>(pnh, "route", "");
  if (!route.empty()) {
    try {
      f.route = qrecover::io::load_route_or_named(route);
    } catch (const qrecover::Error& e) {
      magni::throw_bad_param(pnh, "route", route, e.what());
    }
  }
  // The route's start unless told: where the learner's first lap begins.
  const Pose2D start = f.route ? f.route->start_pose() : Pose2D{};
  s.start.x = magni::number_param(pnh, "start_x", start.x, -1e6, 1e6);
  s.start.y = magni::number_param(pnh, "start_y", start.y, -1e6, 1e6);
  s.start.yaw = deg_to_rad(
      magni::number_param(pnh, "start_yaw_deg", qrecover::rad_to_deg(start.yaw), -360.0, 360.0));
  s.seed = static_cast<std::uint64_t>(magni::count_param(pnh, "seed", 0, 0, 2147483647));
  s.validate();
  f.change = read_change(pnh, scenario);
  read_localization(pnh, scenario, f);
  return f;
}

class FakeMagni {
public:
  FakeMagni(ros::NodeHandle& nh, ros::NodeHandle& pnh, FakeParams params)
      : params_(std::move(params)), robot_(params_.sim) {
    if (params_.route) {
      robot_.follow(*params_.route);
    }
    if (params_.localization) {
      localizer_.emplace(robot_, *params_.localization, params_.localization_seed);
    }
    odom_pub_ = nh.advertise<nav_msgs::Odometry>("odom", 20);
    truth_pub_ = pnh.advertise<nav_msgs::Odometry>("true_odom", 20);
    if (params_.sim_clock) {
      clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 20);
    }
    ros::SubscribeOptions cmd;
    cmd.initByFullCallbackType<const ros::MessageEvent<geometry_msgs::Twist const>&>(
        "cmd_vel", 10, boost::bind(&FakeMagni::on_cmd, this, boost::placeholders::_1));
    cmd.transport_hints = ros::TransportHints().tcpNoDelay();
    cmd_sub_ = nh.subscribe(cmd);
    reset_srv_ = pnh.advertiseService("reset", &FakeMagni::on_reset, this);
    if (params_.publish_tf || localizer_) {
      tf_ = std::make_unique<tf2_ros::TransformBroadcaster>();
    }
    if (params_.publish_tf) {
      geometry_msgs::TransformStamped link;
      link.header.stamp = ros::Time(wall_epoch());
      link.header.frame_id = params_.base_frame;
      link.child_frame_id = params_.base_link_frame;
      link.transform.translation.z = 0.1;
      link.transform.rotation.w = 1.0;
      static_tf_.sendTransform(link);
    }
  }

  /// Runs until a signal or ros::shutdown; returns the process status.
  int run() {
    const double dt = params_.sim.period_s;
    const double wall_dt = dt / params_.time_scale;
    const ros::WallTime wall_start = ros::WallTime::now();
    // Simulated time starts at the wall clock, so stamps are never 0 (tf's "latest").
    sim_start_ = wall_epoch();
    ROS_INFO(
        "qrecover_fake_magni: %.0f Hz, %s clock x%.1f, bias %.2f deg/s, motor ratio %.3f, "
        "latency %.3f s, acceleration limits %s",
        params_.rate_hz, params_.sim_clock ? "simulated" : "wall", params_.time_scale,
        qrecover::rad_to_deg(robot_.active_damage().bias_rad_s), robot_.active_damage().motor_ratio,
        robot_.active_damage().latency_s, params_.sim.robot.acceleration_limits ? "on" : "off");
    if (params_.change) {
      ROS_INFO(
          "qrecover_fake_magni: after %.2f m driven the damage becomes bias %.2f deg/s, "
          "motor ratio %.3f",
          params_.change->after_m, qrecover::rad_to_deg(params_.change->damage.bias_rad_s),
          params_.change->damage.motor_ratio);
    }
    for (std::uint64_t k = 0; !g_stop && ros::ok(); ++k) {
      step_ = k;
      const ros::Time now = sim_time(k);
      publish_clock(now);
      publish_state(now);
      const ros::WallTime due =
          wall_start + ros::WallDuration(static_cast<double>(k + 1) * wall_dt);
      const ros::WallDuration left = due - ros::WallTime::now();
      if (left > ros::WallDuration(0)) {
        left.sleep();
      }
      ros::spinOnce();  // commands and resets that arrived during this step
      const bool timed_out =
          !have_cmd_ || static_cast<double>(k + 1 - cmd_step_) * dt > params_.cmd_timeout_s;
      robot_.command(timed_out ? qrecover::stop_command : cmd_);
      robot_.wait_for_tick();
      driven_m_ += std::fabs(robot_.true_velocity().linear) * dt;
      change_damage_when_due(sim_time(k + 1));
    }
    if (localizer_) {
      ROS_INFO("qrecover_fake_magni: %llu %s -> %s corrections sent",
               static_cast<unsigned long long>(corrections_sent_), params_.map_frame.c_str(),
               params_.odom_frame.c_str());
    }
    ROS_INFO("qrecover_fake_magni: the true pose's largest |cross-track| from %s: %.4f m",
             params_.route ? "the route" : "the start's line", robot_.true_max_abs_cross_track_m());
    // What the base was last told, as a real base would act on it without the timeout: a test
    // of the learner's exit paths reads this line.
    if (last_sender_.empty()) {
      ROS_INFO("qrecover_fake_magni: no cmd_vel received");
    } else {
      ROS_INFO(
          "qrecover_fake_magni: the last cmd_vel received: linear %g m/s, angular %g rad/s, "
          "from %s",
          last_received_.linear, last_received_.angular, last_sender_.c_str());
    }
    return 0;
  }

private:
  void change_damage_when_due(const ros::Time& now) {
    if (!params_.change || changed_ || driven_m_ < params_.change->after_m) {
      return;
    }
    robot_.set_damage(params_.change->damage);
    changed_ = true;
    ROS_INFO(
        "qrecover_fake_magni: damage changed after %.2f m driven (ROS time %.3f): bias "
        "%.2f deg/s, motor ratio %.3f",
        driven_m_, now.toSec(), qrecover::rad_to_deg(robot_.active_damage().bias_rad_s),
        robot_.active_damage().motor_ratio);
  }

  static double wall_epoch() { return std::floor(ros::WallTime::now().toSec()); }

  ros::Time sim_time(std::uint64_t k) const {
    return ros::Time(sim_start_ + static_cast<double>(k) * params_.sim.period_s);
  }

  void on_cmd(const ros::MessageEvent<geometry_msgs::Twist const>& event) {
    const geometry_msgs::Twist::ConstPtr msg = event.getMessage();
    const VelocityCommand c{msg->linear.x, msg->angular.z};
    last_received_ = c;
    last_sender_ = event.getPublisherName();
    if (!std::isfinite(c.linear) || !std::isfinite(c.angular)) {
      ROS_WARN_THROTTLE(1.0, "qrecover_fake_magni: non-finite cmd_vel ignored (stopping)");
      cmd_ = qrecover::stop_command;
    } else {
      cmd_ = c;
    }
    have_cmd_ = true;
    cmd_step_ = step_;
  }

  bool on_reset(std_srvs::Empty::Request& /*req*/, std_srvs::Empty::Response& /*res*/) {
    robot_.begin_episode(qrecover::EpisodeStart{resets_++, qrecover::EpisodeMode::train});
    ROS_INFO("qrecover_fake_magni: reset %zu: placed at the start", resets_);
    // A simulator's localizer starts again with its robot: what it had in flight is void.
    if (localizer_) {
      localizer_->restart();
      odometry_seen_.clear();
      localizer_epoch_ = step_ + 1;
    }
    have_cmd_ = false;
    cmd_ = qrecover::stop_command;
    return true;
  }

  void publish_clock(const ros::Time& now) {
    if (params_.sim_clock) {
      rosgraph_msgs::Clock c;
      c.clock = now;
      clock_pub_.publish(c);
    }
  }

  void fill(nav_msgs::Odometry& m, const ros::Time& now, const Pose2D& p, double v,
            double w) const {
    m.header.stamp = now;
    m.header.frame_id = params_.odom_frame;
    m.child_frame_id = params_.base_frame;
    m.pose.pose.position.x = p.x;
    m.pose.pose.position.y = p.y;
    m.pose.pose.orientation = magni::yaw_quaternion(p.yaw);
    m.twist.twist.linear.x = v;
    m.twist.twist.angular.z = w;
  }

  void publish_state(const ros::Time& now) {
    const Pose2D reported = robot_.pose().value_or(robot_.odometry_pose());
    nav_msgs::Odometry odom;
    fill(odom, now, reported, robot_.odometry_velocity().linear,
         robot_.odometry_velocity().angular);
    odom_pub_.publish(odom);
    if (truth_pub_.getNumSubscribers() > 0) {
      nav_msgs::Odometry truth;
      fill(truth, now, robot_.true_pose(), robot_.true_velocity().linear,
           robot_.true_velocity().angular);
      truth_pub_.publish(truth);
    }
    publish_correction(now, reported);
    if (tf_ && params_.publish_tf) {
      geometry_msgs::TransformStamped t;
      t.header = odom.header;
      t.child_frame_id = params_.base_frame;
      t.transform.translation.x = reported.x;
      t.transform.translation.y = reported.y;
      t.transform.rotation = odom.pose.pose.orientation;
      tf_->sendTransform(t);
    }
  }

  /// The localizer's clock: seconds since it last started (at the start or a reset).
  double localizer_time_s() const {
    return static_cast<double>(step_ - localizer_epoch_) * params_.sim.period_s;
  }

  /// Takes a fix when one is due and publishes, on tf, each correction whose latency has passed.
  void publish_correction(const ros::Time& now, const Pose2D& reported) {
    if (!localizer_ || step_ < localizer_epoch_) {
      return;
    }
    if (params_.localization_stop_after_m > 0.0 && driven_m_ >= params_.localization_stop_after_m) {
      if (!localization_stopped_) {
        localization_stopped_ = true;
        ROS_INFO(
            "qrecover_fake_magni: the %s -> %s correction stops after %.2f m driven (ROS time "
            "%.3f)",
            params_.map_frame.c_str(), params_.odom_frame.c_str(), driven_m_, now.toSec());
      }
      return;
    }
    const double t = localizer_time_s();
    // The odometry as published, for the fixes in flight: one a step over the latency.
    odometry_seen_.push_back({t, reported});
    const double keep_s = params_.localization->latency_s + 2.0 * params_.sim.period_s;
    while (odometry_seen_.size() > 1 && odometry_seen_.front().first < t - keep_s) {
      odometry_seen_.pop_front();
    }
    while (const std::optional<qrecover::PoseFix> fix = localizer_->poll(t)) {
      const auto at =
          std::find_if(odometry_seen_.begin(), odometry_seen_.end(), [&](const auto& o) {
            return std::fabs(o.first - fix->stamp_s) < 1e-6 * params_.sim.period_s;
          });
      if (at == odometry_seen_.end()) {
        continue;  // taken before the odometry kept (cannot happen with keep_s above)
      }
      const Pose2D correction = qrecover::compose(fix->pose, qrecover::inverse(at->second));
      geometry_msgs::TransformStamped c;
      c.header.stamp = now - ros::Duration(t - fix->stamp_s);
      c.header.frame_id = params_.map_frame;
      c.child_frame_id = params_.odom_frame;
      c.transform.translation.x = correction.x;
      c.transform.translation.y = correction.y;
      c.transform.rotation = magni::yaw_quaternion(correction.yaw);
      tf_->sendTransform(c);
      ++corrections_sent_;
    }
  }

  FakeParams params_;
  qrecover::sim::SimRobot robot_;
  std::optional<qrecover::sim::SimLocalization> localizer_;
  std::deque<std::pair<double, Pose2D>> odometry_seen_;
  std::uint64_t localizer_epoch_ = 0;  ///< the step the localizer's clock started at
  std::uint64_t corrections_sent_ = 0;
  bool localization_stopped_ = false;
  ros::Publisher odom_pub_;
  ros::Publisher truth_pub_;
  ros::Publisher clock_pub_;
  ros::Subscriber cmd_sub_;
  ros::ServiceServer reset_srv_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  VelocityCommand cmd_ = qrecover::stop_command;
  VelocityCommand last_received_ = qrecover::stop_command;
  std::string last_sender_;  ///< of last_received_; empty until a command came
  bool have_cmd_ = false;
  std::uint64_t cmd_step_ = 0;
  std::uint64_t step_ = 0;
  std::size_t resets_ = 0;
  double sim_start_ = 0.0;
  double driven_m_ = 0.0;  ///< true distance since start, resets not counted (~change_after_m)
  bool changed_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  magni::init_node(argc, argv, "qrecover_fake_magni", on_signal);
  const int status = magni::run_reporting_errors("qrecover_fake_magni", [] {
    ros::NodeHandle nh;
    ros::NodeHandle pnh("~");
    FakeMagni fake(nh, pnh, read_params(pnh));
    return fake.run();
  });
  ros::shutdown();
  return status;
}
