// MagniRobotIO: qrecover's RobotIO over ROS 1 (roscpp).
//
//   pose          tf2 lookup odometry_frame -> base_frame, /odom (nav_msgs/Odometry) as fallback;
//                 when odom_frame is another frame (a localizer's map), that odometry corrected
//                 by tf's odom_frame -> odometry_frame, blended in (magni_localization.cpp)
//   command       geometry_msgs/Twist on /cmd_vel: handicap, then the Magni's limits
//   wait_for_tick one control period of ROS time (so it follows /use_sim_time), but never
//                 longer than one period of WALL time once the pose has gone stale; a ROS
//                 clock that stands still for stale_timeout_s of wall time stops the robot
//   begin_episode the episode reset: shuttle, service or operator
//
// Safety: a pose not refreshed within stale_timeout_s of wall-clock time, or not finite, is no
// pose: pose() returns nullopt (the trainer then stops and learns nothing from the step) and
// the node publishes zero velocity, even in the middle of a wait. A stop request (SIGINT,
// SIGTERM, ros::shutdown) makes every wait return and publishes zero velocity. Another node
// publishing on /cmd_vel while this one drives stops the robot and the node (fault()), and so
// does a pose that jumps further than the robot can drive, at any time (a restarted odometry:
// the line would be followed in a frame that moved), except across a reset that moves it.
//
// Include this only from C++17 translation units (Debian's message headers break C++20).
#pragma once

#include "qrecover_magni/command_shaping.hpp"
#include "qrecover_magni/ros_conversions.hpp"

#include <qrecover/enum_names.hpp>
#include <qrecover/geometry/path.hpp>
#include <qrecover/geometry/pose.hpp>
#include <qrecover/robot/pose_fusion.hpp>
#include <qrecover/robot/robot_io.hpp>
#include <qrecover/robot/turn_in_place.hpp>

#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <ros/spinner.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <atomic>
#include <cstddef>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace qrecover::magni {

/// How the robot gets back to a start before each episode.
enum class EpisodeReset {
  shuttle,   ///< reset-free: turn on the spot and drive the same line back
  service,   ///< call a std_srvs/Empty service (a simulator's reset)
  operator_  ///< wait until a person calls the node's std_srvs/Trigger ~start_episode
};

inline constexpr KindName<EpisodeReset> episode_reset_names[] = {
    {EpisodeReset::shuttle, "shuttle"},
    {EpisodeReset::service, "service"},
    {EpisodeReset::operator_, "operator"}};
inline constexpr const auto& names_of(EpisodeReset /*tag*/) noexcept { return episode_reset_names; }
inline const char* to_string(EpisodeReset reset) noexcept { return kind_name(reset); }

struct MagniIOParams {
  /// The frame the path is in and the robot is driven in: the odometry's, or a localizer's map.
  std::string odom_frame = "odom";
  /// The odometry's own frame (tf odometry_frame -> base_frame, /odom's frame). When odom_frame
  /// is another, the localizer's correction odom_frame -> odometry_frame is fused in.
  std::string odometry_frame = "odom";
  std::string base_frame = "base_footprint";
  std::string odom_topic = "odom";
  std::string cmd_vel_topic = "cmd_vel";
  bool use_tf = true;    ///< pose from tf2 when it is fresh
  bool use_odom = true;  ///< /odom as fallback

  double stale_timeout_s = 0.25;  ///< wall-clock age beyond which a pose is no pose
  double control_period_s = 0.2;  ///< ROS time between ticks
  double poll_period_s = 0.002;   ///< wall-clock granularity of waits and stale detection
  VelocityLimits limits{};
  Handicap handicap{};

  /// Wall-clock age of the newest odom_frame -> odometry_frame correction beyond which there is
  /// no pose (the localizer stopped): the robot stops until one comes.
  double localization_timeout_s = 2.0;
  /// The blend's time constant (qrecover/robot/pose_fusion.hpp); 0: each correction at once.
  double localization_blend_s = 1.0;
  /// Driven in a localizer's frame: odom_frame is not the odometry's.
  bool localized() const noexcept { return odom_frame != odometry_frame; }
  /// The fusion of the localizer's corrections with the odometry.
  FusionParams fusion() const;

  EpisodeReset reset = EpisodeReset::service;
  std::string reset_service = "/qrecover_fake_magni/reset";
  /// The path of service-reset episodes: a line through (x, y) along heading.
  Pose2D service_path{};
  double shuttle_turn_rate_rad_s = 0.6;
  double shuttle_heading_tolerance_rad = 0.05;
  double shuttle_turn_timeout_s = 30.0;  ///< ROS time allowed for the turn
  double shuttle_latency_s = 0.0;        ///< how late commands act: the learner's latency_s

  /// The turn on the spot of a shuttle reset (qrecover/robot/turn_in_place.hpp).
  TurnInPlaceParams shuttle_turn() const;

  /// Reads every parameter from `pnh` (names in docs/magni.md); throws InvalidParameter.
  static MagniIOParams from_ros(const ros::NodeHandle& pnh);
  void validate() const;
};

/// Where one pose came from and when (wall clock) it was seen.
struct PoseSample {
  Pose2D pose{};
  ros::WallTime seen{};
  ros::Time stamp{};
  bool valid = false;  ///< finite and present
  bool from_tf = false;
};

/// A pose from /odom or tf (a position and an orientation), seen now; yaw is NaN when the
/// orientation is not usable.
template <class Position, class Orientation>
PoseSample sample_of(const Position& p, const Orientation& q, const ros::Time& stamp) {
  PoseSample s;
  s.seen = ros::WallTime::now();
  s.stamp = stamp;
  s.pose = {p.x, p.y, yaw_of(q.x, q.y, q.z, q.w)};
  s.valid = is_finite(s.pose);
  return s;
}

class MagniRobotIO {
public:
  MagniRobotIO(ros::NodeHandle nh, ros::NodeHandle pnh, MagniIOParams params);
  ~MagniRobotIO();
  MagniRobotIO(const MagniRobotIO&) = delete;
  MagniRobotIO& operator=(const MagniRobotIO&) = delete;

  // ---- RobotIO ---------------------------------------------------------------------------
  std::optional<Pose2D> pose();
  void command(const VelocityCommand& cmd);
  bool wait_for_tick();
  bool begin_episode(const EpisodeStart& start);
  /// The next episode goes on from the last one's motion, no reset and no stop (a closed
  /// route's next lap: qrecover::RouteDriver).
  void continue_episode(const EpisodeStart& start);

  // ---- node -------------------------------------------------------------------------------
  /// Publishes zero velocity now and gives the transport a moment to send it.
  void stop_and_flush();
  /// The line of the current episode (set by begin_episode).
  const StraightLine& path() const noexcept { return path_; }
  const MagniIOParams& params() const noexcept { return params_; }
  /// What was last published on /cmd_vel.
  const VelocityCommand& last_sent() const noexcept { return last_sent_; }
  /// True while a fresh, finite pose is available.
  bool pose_fresh();
  /// For a person: why there is no usable pose (none fresh, or not finite).
  std::string why_no_pose();
  /// Why the IO stopped the robot and the node on its own (another node drove /cmd_vel), if it did.
  std::optional<std::string> fault() const;

  /// Wall-clock seconds from the arrival of the pose a command was computed from to the
  /// publication of that command, one sample per command (capacity fixed at construction).
  const std::vector<double>& pose_to_command_s() const noexcept { return pose_to_command_s_; }
  /// Wall-clock seconds from the end of a tick's wait to the publication of the next command.
  const std::vector<double>& tick_to_command_s() const noexcept { return tick_to_command_s_; }

  /// Process-wide stop request, set by the node's signal handler (async-signal-safe).
  static void request_stop() noexcept;
  static bool stop_requested() noexcept;
  /// Not asked to stop and roscpp still running.
  static bool ok();

private:
  void on_odom(const nav_msgs::Odometry::ConstPtr& msg);
  void on_cmd_vel(const ros::MessageEvent<geometry_msgs::Twist const>& event);
  /// Stops everything when another node has published /cmd_vel while this one drives.
  void check_cross_talk();
  bool on_start_episode(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  void refresh_tf();
  /// The newest pose within stale_timeout_s (tf first), valid or not, and where it came from.
  std::optional<PoseSample> latest(std::string* source);
  /// The same, when valid and not a jump (watch_for_jump), and with localization while the
  /// correction is fresh.
  std::optional<PoseSample> freshest();
  /// With localization: takes a new odom_frame -> odometry_frame correction from tf.
  void refresh_correction();
  /// With localization: a usable correction newer than localization_timeout_s (wall clock).
  bool correction_fresh() const;
  /// For a person: why the correction is not usable.
  std::string why_no_correction() const;
  /// After a reset that may move the robot: only a correction stamped later counts, taken at once.
  void restart_correction();
  /// One period of the blend on the newest odometry (once a tick).
  void step_fusion(const ros::Time& now);
  /// A fault when `s` lies further from the previous pose of its source than the robot can
  /// drive in the time between them.
  void watch_for_jump(const PoseSample& s);

  void publish(const VelocityCommand& cmd);
  /// Publishes zero while waiting `seconds` of wall time (or until a stop request).
  bool idle_wall(double seconds);
  bool wait_for_fresh_pose();
  bool reset_by_service();
  bool reset_by_operator();
  bool reset_by_shuttle(const EpisodeStart& start);
  void restart_schedule();
  /// Notes when ROS time last moved; past stale_timeout_s of wall time without a move the
  /// clock counts as stopped: zero velocity and a warning, until it moves again.
  void watch_clock(const ros::Time& now, const ros::WallTime& wall);
  /// A fresh pose, a running clock and no stop request.
  bool may_move();

  MagniIOParams params_;
  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  ros::Publisher cmd_pub_;
  TurnInPlace<> shuttle_turn_;  ///< keeps its learned correction from turn to turn

  // /odom (and the watch on /cmd_vel) arrive on their own queue and thread, so the arrival
  // time of a pose is taken when it arrives.
  ros::CallbackQueue odom_queue_;
  ros::Subscriber odom_sub_;
  std::unique_ptr<ros::AsyncSpinner> odom_spinner_;
  std::mutex odom_mutex_;
  PoseSample odom_{};
  // Our own /cmd_vel, watched on the same thread: one robot, one driver.
  ros::Subscriber cmd_watch_sub_;
  std::atomic<bool> driving_{false};
  std::string foreign_driver_;  ///< guarded by odom_mutex_
  std::optional<std::string> fault_;

  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  PoseSample tf_{};

  // Localization (odom_frame is a localizer's): the correction from tf, fused with the odometry.
  std::optional<PoseFusion<>> fusion_;
  PoseSample correction_{};       ///< the newest correction seen (its stamp, when first seen)
  ros::Time correction_after_{};  ///< corrections stamped at or before this are void (a reset)
  bool correction_snap_ = true;   ///< the next correction is taken at once

  ros::ServiceServer start_server_;
  bool start_requested_ = false;
  std::size_t episodes_begun_ = 0;
  bool have_path_ = false;

  StraightLine path_{};
  ros::Time next_tick_{};
  ros::Time last_now_{};
  ros::WallTime last_tick_wall_{};
  ros::WallTime clock_moved_{};  ///< when ROS time last changed
  ros::WallTime clock_stopped_at_{};
  bool clock_stopped_ = false;
  bool had_pose_ = false;  ///< at the last poll of a wait: warn once per loss
  /// The previous pose of each source (/odom, tf), for watch_for_jump.
  std::optional<PoseSample> watched_[2];
  /// Off while a reset may move the robot (a service reset, an operator placing it).
  bool jump_watch_on_ = true;
  const char* phase_ = "before the first episode";  ///< named by a jump's fault
  ros::WallTime used_pose_seen_{};
  bool fresh_pose_used_ = false;
  VelocityCommand last_sent_ = stop_command;
  std::vector<double> pose_to_command_s_;
  std::vector<double> tick_to_command_s_;
};

/// For a node that stops without a MagniRobotIO (refused before it drove, or failed): publishes
/// zero velocity on `cmd_vel_topic` and gives every subscriber the master knows (the base) up to
/// 2 s to receive it, unless another node publishes there (a learner that drives on). A learner
/// replaced by one that is then refused would otherwise leave the base on its last command.
void send_exit_zero(const ros::NodeHandle& nh, const std::string& cmd_vel_topic);

static_assert(is_robot_io_v<MagniRobotIO>, "MagniRobotIO must satisfy qrecover's RobotIO");

}  // namespace qrecover::magni
