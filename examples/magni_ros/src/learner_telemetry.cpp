#include "learner_telemetry.hpp"

#include "qrecover_magni/ros_conversions.hpp"

#include <qrecover/geometry/angles.hpp>

#include <fmt/format.h>
#include <geometry_msgs/PoseStamped.h>
#include <std_msgs/String.h>
#include <visualization_msgs/MarkerArray.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

namespace qrecover::magni {
namespace {

geometry_msgs::PoseStamped pose_stamped(const Pose2D& p, const std::string& frame) {
  geometry_msgs::PoseStamped s;
  s.header.frame_id = frame;
  s.pose.position.x = p.x;
  s.pose.position.y = p.y;
  s.pose.orientation = magni::yaw_quaternion(p.yaw);
  return s;
}

}  // namespace

Telemetry::Telemetry(ros::NodeHandle& nh, std::string frame, double episode_length_m)
    : frame_(std::move(frame)), episode_length_m_(episode_length_m) {
  episode_pub_ = nh.advertise<std_msgs::String>("qrecover/episode", 100, true);
  target_pub_ = nh.advertise<nav_msgs::Path>("qrecover/target_path", 1, true);
  trajectory_pub_ = nh.advertise<nav_msgs::Path>("qrecover/trajectory", 5, true);
  marker_pub_ = nh.advertise<visualization_msgs::MarkerArray>("qrecover/markers", 10);
}

void Telemetry::begin(const StraightLine& line) {
  nav_msgs::Path target;
  target.header.frame_id = frame_;
  target.header.stamp = ros::Time::now();
  const Point2D o = line.origin();
  const double h = line.heading();
  const double length = episode_length_m_ + 0.5;
  for (const double s : {-0.5, length}) {
    target.poses.push_back(pose_stamped({o.x + s * std::cos(h), o.y + s * std::sin(h), h}, frame_));
  }
  publish_target(target);
}

void Telemetry::begin(const Route& route) {
  nav_msgs::Path target;
  target.header.frame_id = frame_;
  target.header.stamp = ros::Time::now();
  const double spacing_m = 0.05;
  const auto points = static_cast<std::size_t>(std::ceil(route.length() / spacing_m));
  for (std::size_t i = 0; i <= points; ++i) {
    const double progress = std::min(route.length(), static_cast<double>(i) * spacing_m);
    // A closed route's last point is its start again: the loop drawn closed.
    target.poses.push_back(
        pose_stamped(route.pose_at(route.closed() && i == points ? 0.0 : progress), frame_));
  }
  publish_target(target);
}

void Telemetry::publish_target(const nav_msgs::Path& target) {
  target_pub_.publish(target);
  trajectory_.poses.clear();
  trajectory_.header.frame_id = frame_;
}

void Telemetry::step(const Pose2D& pose, double combined_angle, std::size_t state,
                     std::size_t action, const VelocityCommand& cmd) {
  trajectory_.poses.push_back(pose_stamped(pose, frame_));
  if (trajectory_.poses.size() % 10 == 1) {
    trajectory_.header.stamp = ros::Time::now();
    trajectory_pub_.publish(trajectory_);
  }
  visualization_msgs::MarkerArray markers;
  visualization_msgs::Marker arrow;
  arrow.header.frame_id = frame_;
  arrow.header.stamp = ros::Time::now();
  arrow.ns = "qrecover";
  arrow.id = 0;
  arrow.type = visualization_msgs::Marker::ARROW;
  arrow.action = visualization_msgs::Marker::ADD;
  arrow.pose = pose_stamped({pose.x, pose.y, pose.yaw + combined_angle}, frame_).pose;
  arrow.scale.x = 0.5;
  arrow.scale.y = 0.03;
  arrow.scale.z = 0.03;
  arrow.color.r = 1.0F;
  arrow.color.g = 0.6F;
  arrow.color.a = 1.0F;
  markers.markers.push_back(arrow);
  visualization_msgs::Marker text = arrow;
  text.id = 1;
  text.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
  text.pose = pose_stamped({pose.x, pose.y, 0.0}, frame_).pose;
  text.pose.position.z = 0.5;
  text.scale.x = text.scale.y = 0.0;
  text.scale.z = 0.12;
  text.color.r = text.color.g = text.color.b = 1.0F;
  text.text = fmt::format("angle {:+.1f} deg  state {}  action {} ({:+.0f} deg/s)",
                          rad_to_deg(combined_angle), state, action, rad_to_deg(cmd.angular));
  markers.markers.push_back(text);
  marker_pub_.publish(markers);
}

void Telemetry::end(const EpisodeRecord& record, const std::string& json) {
  trajectory_.poses.clear();
  for (const StepRecord& s : record.steps) {
    trajectory_.poses.push_back(pose_stamped(s.pose, frame_));
  }
  trajectory_.header.stamp = ros::Time::now();
  trajectory_pub_.publish(trajectory_);
  std_msgs::String msg;
  msg.data = json;
  episode_pub_.publish(msg);
}

double driven_m(const Pose2D& start, const std::vector<StepRecord>& steps, std::size_t upto) {
  double d = 0.0;
  Point2D last{start.x, start.y};
  // By the trainer's step numbers: steps lost to a gap in the poses are not recorded.
  for (std::size_t i = 0; i < steps.size() && steps[i].step <= upto; ++i) {
    const Point2D p{steps[i].pose.x, steps[i].pose.y};
    d += std::hypot(p.x - last.x, p.y - last.y);
    last = p;
  }
  return d;
}

std::string episode_json(const EpisodeSummary& s, std::size_t training_episodes, bool learned,
                         const std::string& config, double driven_total_m,
                         const EpisodeDetection& detection) {
  nlohmann::json j = {{"episode", s.index},
                      {"mode", to_string(s.mode)},
                      {"learned", learned},
                      {"passed", s.passed},
                      {"training_episodes", training_episodes},
                      {"config", config},
                      {"end", to_string(s.end)},
                      {"steps", s.steps},
                      {"learned_steps", s.learned_steps},
                      {"guarded_steps", s.guarded_steps},
                      {"stale_ticks", s.stale_ticks},
                      {"progress_m", s.progress_m},
                      {"rms_cross_track_m", s.rms_cross_track_m},
                      {"window_max_abs_cross_track_m", s.window_max_abs_cross_track_m},
                      {"max_abs_cross_track_m", s.max_abs_cross_track_m},
                      {"shielded_steps", s.shielded_steps},
                      {"total_reward", s.total_reward},
                      {"driven_m", driven_total_m},
                      {"change_detections", detection.count}};
  if (s.end == EpisodeEnd::aborted) {
    j["abort_reason"] = to_string(s.abort_reason);
  }
  if (detection.step) {
    j["change_detected_at_step"] = *detection.step;
    j["change_detected_driven_m"] = detection.driven_m;
  }
  return j.dump();
}

std::string episode_line(const EpisodeSummary& s, std::size_t training_episodes,
                         const std::optional<std::size_t>& learned_after,
                         const EpisodeDetection& detection) {
  const long rms_mm = std::lround(1e3 * evaluation_rms_m(s));
  // How far the robot left the path, and how often the lane stepped in (docs/metrics.md).
  const std::string reach = fmt::format(
      ", max |cross-track| {} mm{}", std::lround(1e3 * s.max_abs_cross_track_m),
      s.shielded_steps > 0 ? fmt::format(" ({} steps kept in the lane)", s.shielded_steps)
                           : std::string());
  if (s.mode == EpisodeMode::train) {
    // An aborted episode's updates are kept (docs/magni.md): each came from a step with a fresh
    // pose before and after it, as in any other episode.
    const std::string end =
        s.end == EpisodeEnd::aborted
            ? fmt::format("aborted ({}; its {} learned steps stay in the table)",
                          to_string(s.abort_reason), s.learned_steps)
            : std::string(to_string(s.end));
    return fmt::format(
        "training episode {} ({} in the table): {} after {} steps, {:.2f} m, RMS {} mm{}{}",
        s.index, training_episodes, end, s.steps, s.progress_m, rms_mm, reach,
        detection.step ? fmt::format(", damage change detected at step {}", *detection.step)
                       : std::string());
  }
  const std::string learned =
      learned_after ? fmt::format("learned after {} training episodes", *learned_after)
                    : std::string("not learned yet");
  return fmt::format("evaluation {} {}: {}, RMS {} mm{}{}", s.index, s.passed ? "passed" : "failed",
                     learned, rms_mm, reach,
                     s.end == EpisodeEnd::terminated ? "" : fmt::format(" ({})", to_string(s.end)));
}

}  // namespace qrecover::magni
