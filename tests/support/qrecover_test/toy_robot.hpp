// Test doubles for qrecover::RobotIO.
//
// ToyRobot: an ideal unicycle integrated exactly over each control period, with a constant
// turn-rate bias (the "damage") added while it drives, plus switchable faults (stale poses,
// shutdown, refusing an episode). It records every command it receives.
#pragma once

#include <qrecover/action/action_set.hpp>
#include <qrecover/geometry/angles.hpp>
#include <qrecover/geometry/pose.hpp>
#include <qrecover/robot/robot_io.hpp>

#include <cmath>
#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

namespace qrecover_test {

struct ToyRobotParams {
  double period_s = 0.2;
  /// Added to the commanded turn rate whenever the commanded speed is non-zero (rad/s).
  double bias_rad_s = qrecover::deg_to_rad(-10.0);
  qrecover::Pose2D start{};
};

/// Exact unicycle motion for `dt` seconds at speed v and turn rate w.
inline qrecover::Pose2D unicycle_step(const qrecover::Pose2D& p, double v, double w, double dt) {
  qrecover::Pose2D q = p;
  if (std::fabs(w) < 1e-12) {
    q.x += v * dt * std::cos(p.yaw);
    q.y += v * dt * std::sin(p.yaw);
  } else {
    const double yaw = p.yaw + w * dt;
    q.x += v / w * (std::sin(yaw) - std::sin(p.yaw));
    q.y -= v / w * (std::cos(yaw) - std::cos(p.yaw));
    q.yaw = qrecover::wrap_angle(yaw);
  }
  return q;
}

/// A command as the robot received it: in which episode (begin_episode calls so far) and at
/// which tick of it.
struct SentCommand {
  std::size_t episode = 0;
  std::size_t tick = 0;
  qrecover::VelocityCommand command{};
};

class ToyRobot {
public:
  /// What pose() reports at a tick; by default the true pose. Return nullopt or a NaN pose to
  /// simulate a stale or broken localisation.
  using Sensor = std::function<std::optional<qrecover::Pose2D>(std::size_t tick_in_episode,
                                                               const qrecover::Pose2D& truth)>;

  explicit ToyRobot(ToyRobotParams params = {}) : params_(params), pose_(params.start) {}

  // --- RobotIO ---
  std::optional<qrecover::Pose2D> pose() {
    ++pose_calls;
    if (sensor) {
      return sensor(ticks_in_episode_, pose_);
    }
    return pose_;
  }
  void command(const qrecover::VelocityCommand& cmd) {
    current_ = cmd;
    commands.push_back(SentCommand{starts.size(), ticks_in_episode_, cmd});
  }
  bool wait_for_tick() {
    if (shutdown_at_tick && total_ticks == *shutdown_at_tick) {
      return false;
    }
    const double w = current_.angular + (current_.linear != 0.0 ? params_.bias_rad_s : 0.0);
    pose_ = unicycle_step(pose_, current_.linear, w, params_.period_s);
    ++total_ticks;
    ++ticks_in_episode_;
    return true;
  }
  bool begin_episode(const qrecover::EpisodeStart& start) {
    starts.push_back(start);
    if (refuse_from_episode && starts.size() > *refuse_from_episode) {
      return false;
    }
    pose_ = params_.start;
    current_ = qrecover::stop_command;
    ticks_in_episode_ = 0;
    return true;
  }

  // --- inspection and fault switches ---
  const qrecover::Pose2D& true_pose() const noexcept { return pose_; }
  void set_true_pose(const qrecover::Pose2D& p) noexcept { pose_ = p; }
  const qrecover::VelocityCommand& current_command() const noexcept { return current_; }
  std::size_t ticks_in_episode() const noexcept { return ticks_in_episode_; }
  const ToyRobotParams& params() const noexcept { return params_; }

  Sensor sensor;
  /// wait_for_tick() returns false once this many ticks have passed in total.
  std::optional<std::size_t> shutdown_at_tick;
  /// begin_episode() returns false from the (n+1)-th call on.
  std::optional<std::size_t> refuse_from_episode;

  std::vector<SentCommand> commands;
  std::vector<qrecover::EpisodeStart> starts;
  std::size_t total_ticks = 0;
  std::size_t pose_calls = 0;

private:
  ToyRobotParams params_;
  qrecover::Pose2D pose_;
  qrecover::VelocityCommand current_{};
  std::size_t ticks_in_episode_ = 0;
};

static_assert(qrecover::is_robot_io_v<ToyRobot>);

}  // namespace qrecover_test
