// MagniRobotIO: its parameters, the pose from tf or /odom, the commands it sends, and the watch
// on another node driving the robot. The schedule is in magni_tick.cpp, the episode resets in
// magni_episode_reset.cpp.
#include "qrecover_magni/magni_robot_io.hpp"

#include "qrecover_magni/ros_params.hpp"

#include <qrecover/geometry/angles.hpp>

#include <geometry_msgs/Twist.h>
#include <tf2/exceptions.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <utility>

namespace qrecover::magni {

namespace {

volatile std::sig_atomic_t g_stop_requested = 0;

constexpr std::size_t latency_capacity = 200000;

}  // namespace

MagniIOParams MagniIOParams::from_ros(const ros::NodeHandle& pnh) {
  MagniIOParams p;
  p.odom_frame = param_or<std::string>(pnh, "odom_frame", p.odom_frame);
  p.odometry_frame = param_or<std::string>(pnh, "odometry_frame", p.odometry_frame);
  p.localization_timeout_s =
      positive_param(pnh, "localization_timeout_s", p.localization_timeout_s, 60.0);
  p.localization_blend_s =
      number_param(pnh, "localization_blend_s", p.localization_blend_s, 0.0, 100.0);
  p.base_frame = param_or<std::string>(pnh, "base_frame", p.base_frame);
  p.odom_topic = param_or<std::string>(pnh, "odom_topic", p.odom_topic);
  p.cmd_vel_topic = param_or<std::string>(pnh, "cmd_vel_topic", p.cmd_vel_topic);
  p.use_tf = param_or<bool>(pnh, "use_tf", p.use_tf);
  p.use_odom = param_or<bool>(pnh, "use_odom", p.use_odom);
  if (!p.use_tf && !p.use_odom) {
    throw_bad_param(pnh, "use_odom", "false", "use_tf or use_odom must be true (no pose source)");
  }
  p.stale_timeout_s = positive_param(pnh, "stale_timeout_s", p.stale_timeout_s, 10.0);
  p.control_period_s = positive_param(pnh, "control_period_s", p.control_period_s, 10.0);
  p.limits.max_linear_m_s = positive_param(pnh, "max_linear_m_s", p.limits.max_linear_m_s, 1.0);
  p.limits.max_angular_rad_s =
      positive_param(pnh, "max_angular_rad_s", p.limits.max_angular_rad_s, 2.0);
  p.handicap.bias_rad_s = deg_to_rad(number_param(pnh, "handicap_bias_deg_s", 0.0, -90.0, 90.0));
  p.handicap.motor_ratio = positive_param(pnh, "handicap_motor_ratio", 1.0, 10.0);
  p.handicap.wheel_separation_m =
      positive_param(pnh, "wheel_separation_m", p.handicap.wheel_separation_m, 2.0);
  p.reset = kind_param(pnh, "episode_reset", EpisodeReset::service);
  p.reset_service = param_or<std::string>(pnh, "reset_service", p.reset_service);
  p.service_path.x = number_param(pnh, "path_x", 0.0, -1e6, 1e6);
  p.service_path.y = number_param(pnh, "path_y", 0.0, -1e6, 1e6);
  p.service_path.yaw = deg_to_rad(number_param(pnh, "path_heading_deg", 0.0, -360.0, 360.0));
  p.shuttle_turn_rate_rad_s =
      positive_param(pnh, "shuttle_turn_rate_rad_s", p.shuttle_turn_rate_rad_s, 2.0);
  p.validate();
  return p;
}

void MagniIOParams::validate() const {
  qrecover::require_parameter(!odom_frame.empty(), "odom_frame", odom_frame, "must not be empty");
  qrecover::require_parameter(!base_frame.empty(), "base_frame", base_frame, "must not be empty");
  qrecover::require_parameter(!odometry_frame.empty(), "odometry_frame", odometry_frame,
                              "must not be empty");
  qrecover::require_parameter(std::isfinite(localization_timeout_s) && localization_timeout_s > 0.0,
                              "localization_timeout_s", localization_timeout_s, "must be > 0");
  qrecover::require_parameter(std::isfinite(stale_timeout_s) && stale_timeout_s > 0.0,
                              "stale_timeout_s", stale_timeout_s, "must be > 0");
  qrecover::require_parameter(std::isfinite(control_period_s) && control_period_s > 0.0,
                              "control_period_s", control_period_s, "must be > 0");
  qrecover::require_parameter(std::isfinite(poll_period_s) && poll_period_s > 0.0, "poll_period_s",
                              poll_period_s, "must be > 0");
  limits.validate();
  handicap.validate();
  shuttle_turn().validate();
  if (localized()) {
    fusion().validate();
  }
}

FusionParams MagniIOParams::fusion() const {
  FusionParams f;
  f.period_s = control_period_s;
  f.blend_time_s = localization_blend_s;
  return f;
}

TurnInPlaceParams MagniIOParams::shuttle_turn() const {
  TurnInPlaceParams t;
  t.max_rate_rad_s = shuttle_turn_rate_rad_s;
  t.max_command_rad_s = limits.max_angular_rad_s;
  t.tolerance_rad = shuttle_heading_tolerance_rad;
  t.timeout_s = shuttle_turn_timeout_s;
  t.period_s = control_period_s;
  t.latency_s = shuttle_latency_s;
  return t;
}

void MagniRobotIO::request_stop() noexcept { g_stop_requested = 1; }
bool MagniRobotIO::stop_requested() noexcept { return g_stop_requested != 0; }
bool MagniRobotIO::ok() { return !stop_requested() && ros::ok(); }

MagniRobotIO::MagniRobotIO(ros::NodeHandle nh, ros::NodeHandle pnh, MagniIOParams params)
    : params_(std::move(params)),
      nh_(std::move(nh)),
      pnh_(std::move(pnh)),
      shuttle_turn_(params_.shuttle_turn()) {
  params_.validate();
  clock_moved_ = ros::WallTime::now();
  pose_to_command_s_.reserve(latency_capacity);
  tick_to_command_s_.reserve(latency_capacity);
  cmd_pub_ = nh_.advertise<geometry_msgs::Twist>(params_.cmd_vel_topic, 10);
  if (params_.use_odom) {
    ros::SubscribeOptions options = ros::SubscribeOptions::create<nav_msgs::Odometry>(
        params_.odom_topic, 5, boost::bind(&MagniRobotIO::on_odom, this, boost::placeholders::_1),
        ros::VoidPtr(), &odom_queue_);
    options.transport_hints = ros::TransportHints().tcpNoDelay();
    odom_sub_ = nh_.subscribe(options);
  }
  {
    ros::SubscribeOptions options;
    options.initByFullCallbackType<const ros::MessageEvent<geometry_msgs::Twist const>&>(
        params_.cmd_vel_topic, 20,
        boost::bind(&MagniRobotIO::on_cmd_vel, this, boost::placeholders::_1));
    options.callback_queue = &odom_queue_;
    cmd_watch_sub_ = nh_.subscribe(options);
  }
  odom_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &odom_queue_);
  odom_spinner_->start();
  if (params_.localized()) {
    fusion_.emplace(params_.fusion());
  }
  if (params_.use_tf || params_.localized()) {
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(5.0));
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh_, true);
  }
  if (params_.reset == EpisodeReset::operator_) {
    start_server_ = pnh_.advertiseService("start_episode", &MagniRobotIO::on_start_episode, this);
  }
}

MagniRobotIO::~MagniRobotIO() {
  try {
    publish(stop_command);
    if (odom_spinner_) {
      odom_spinner_->stop();
    }
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw
  }
}

void MagniRobotIO::on_odom(const nav_msgs::Odometry::ConstPtr& msg) {
  const PoseSample s =
      sample_of(msg->pose.pose.position, msg->pose.pose.orientation, msg->header.stamp);
  const std::lock_guard<std::mutex> lock(odom_mutex_);
  odom_ = s;
}

void MagniRobotIO::on_cmd_vel(const ros::MessageEvent<geometry_msgs::Twist const>& event) {
  if (!driving_ || event.getPublisherName() == ros::this_node::getName()) {
    return;
  }
  const std::lock_guard<std::mutex> lock(odom_mutex_);
  if (foreign_driver_.empty()) {
    foreign_driver_ = event.getPublisherName();
  }
}

void MagniRobotIO::check_cross_talk() {
  if (fault_) {
    return;
  }
  std::string other;
  {
    const std::lock_guard<std::mutex> lock(odom_mutex_);
    other = foreign_driver_;
  }
  if (other.empty()) {
    return;
  }
  // Two drivers on one robot (a second learner, a teleop): neither knows what the robot does.
  fault_ = fmt::format(
      "another node ({}) publishes {} while this one drives: one node may drive "
      "the robot at a time",
      other, nh_.resolveName(params_.cmd_vel_topic));
  ROS_ERROR("qrecover: %s; stopping", fault_->c_str());
  publish(stop_command);
  request_stop();
}

std::optional<std::string> MagniRobotIO::fault() const { return fault_; }

bool MagniRobotIO::on_start_episode(std_srvs::Trigger::Request& /*req*/,
                                    std_srvs::Trigger::Response& res) {
  start_requested_ = true;
  res.success = true;
  res.message = fmt::format("episode {} starts", episodes_begun_);
  return true;
}

void MagniRobotIO::refresh_tf() {
  if (!params_.use_tf) {
    return;
  }
  geometry_msgs::TransformStamped t;
  try {
    t = tf_buffer_->lookupTransform(params_.odometry_frame, params_.base_frame, ros::Time(0));
  } catch (const tf2::TransformException&) {
    return;  // not (yet) available: only the age of the last one counts
  }
  // A transform counts as new when its stamp changes; its age runs from when we first saw it.
  if (tf_.seen.isZero() || t.header.stamp != tf_.stamp) {
    tf_ = sample_of(t.transform.translation, t.transform.rotation, t.header.stamp);
    tf_.from_tf = true;
  }
}

std::optional<PoseSample> MagniRobotIO::latest(std::string* source) {
  refresh_tf();
  const ros::WallTime now = ros::WallTime::now();
  const auto fresh = [&](const PoseSample& s) {
    return !s.seen.isZero() && (now - s.seen).toSec() <= params_.stale_timeout_s;
  };
  // tf first; a fresh but invalid tf pose is no pose, whatever /odom says (same source).
  if (params_.use_tf && fresh(tf_)) {
    if (source != nullptr) {
      *source = fmt::format("tf {} -> {}", params_.odometry_frame, params_.base_frame);
    }
    return tf_;
  }
  if (params_.use_odom) {
    PoseSample odom;
    {
      const std::lock_guard<std::mutex> lock(odom_mutex_);
      odom = odom_;
    }
    if (fresh(odom)) {
      if (source != nullptr) {
        *source = nh_.resolveName(params_.odom_topic);
      }
      return odom;
    }
  }
  return std::nullopt;
}

std::optional<PoseSample> MagniRobotIO::freshest() {
  const std::optional<PoseSample> s = latest(nullptr);
  if (!s || !s->valid) {
    return std::nullopt;
  }
  watch_for_jump(*s);
  if (fault_) {
    return std::nullopt;  // after a fault no pose is fit to drive on
  }
  if (fusion_) {
    refresh_correction();
    if (!correction_fresh()) {
      return std::nullopt;
    }
  }
  return s;
}

void MagniRobotIO::watch_for_jump(const PoseSample& s) {
  std::optional<PoseSample>& watched = watched_[s.from_tf ? 1 : 0];
  if (watched && watched->seen == s.seen) {
    return;  // the same sample
  }
  const std::optional<PoseSample> before = std::exchange(watched, s);
  if (!before || !jump_watch_on_ || fault_) {
    return;
  }
  // Time between the two poses by their stamps (a restarted base's may go back: no time), at
  // most a stale pose's age: past it the node has already stopped the robot.
  const double dt_s = std::clamp((s.stamp - before->stamp).toSec(), 0.0, params_.stale_timeout_s);
  const double moved_m = std::hypot(s.pose.x - before->pose.x, s.pose.y - before->pose.y);
  const double turned_rad = std::fabs(wrap_angle(s.pose.yaw - before->pose.yaw));
  // Twice the limits, and a margin for odometry noise and quantisation.
  if (moved_m <= 0.1 + 2.0 * params_.limits.max_linear_m_s * dt_s &&
      turned_rad <= 0.25 + 2.0 * params_.limits.max_angular_rad_s * dt_s) {
    return;
  }
  fault_ = fmt::format(
      "the pose jumped {:.2f} m and {:.0f} deg {} ({:.3f} s apart, faster than the robot "
      "drives): the base restarted its odometry, or the robot was moved by hand, and this "
      "node's line is in the old frame. Place the robot where it may drive its line and start "
      "the node again (the table is kept)",
      moved_m, rad_to_deg(turned_rad), phase_, (s.stamp - before->stamp).toSec());
  ROS_ERROR("qrecover: %s; stopping", fault_->c_str());
  publish(stop_command);
  request_stop();
}

std::string MagniRobotIO::why_no_pose() {
  std::string source;
  if (const std::optional<PoseSample> s = latest(&source)) {
    if (!s->valid) {
      return fmt::format("the pose from {} is not finite (x {}, y {}, yaw {})", source, s->pose.x,
                         s->pose.y, s->pose.yaw);
    }
    return fusion_ && !correction_fresh() ? why_no_correction() : "the pose is fresh";
  }
  const std::string tf = fmt::format("tf {} -> {}", params_.odometry_frame, params_.base_frame);
  const std::string odom = nh_.resolveName(params_.odom_topic);
  return fmt::format("no pose newer than {} s of wall time from {}", params_.stale_timeout_s,
                     params_.use_tf && params_.use_odom ? tf + " or " + odom
                     : params_.use_tf                   ? tf
                                                        : odom);
}

bool MagniRobotIO::pose_fresh() { return freshest().has_value(); }

std::optional<Pose2D> MagniRobotIO::pose() {
  const std::optional<PoseSample> s = freshest();
  fresh_pose_used_ = s.has_value();
  if (!s) {
    return std::nullopt;
  }
  used_pose_seen_ = s->seen;
  return fusion_ ? fusion_->corrected(s->pose) : s->pose;
}

void MagniRobotIO::publish(const VelocityCommand& cmd) {
  geometry_msgs::Twist msg;
  msg.linear.x = cmd.linear;
  msg.angular.z = cmd.angular;
  cmd_pub_.publish(msg);
  last_sent_ = cmd;
}

bool MagniRobotIO::may_move() { return ok() && !clock_stopped_ && pose_fresh(); }

void MagniRobotIO::command(const VelocityCommand& cmd) {
  check_cross_talk();
  // Never move on a stale pose or a stopped clock, whatever was asked.
  if (cmd == stop_command || !may_move()) {
    publish(stop_command);
    return;
  }
  publish(shape_command(cmd, params_.handicap, params_.limits));
  const ros::WallTime now = ros::WallTime::now();
  if (fresh_pose_used_ && pose_to_command_s_.size() < latency_capacity) {
    pose_to_command_s_.push_back((now - used_pose_seen_).toSec());
  }
  if (!last_tick_wall_.isZero() && tick_to_command_s_.size() < latency_capacity) {
    tick_to_command_s_.push_back((now - last_tick_wall_).toSec());
  }
}

}  // namespace qrecover::magni
