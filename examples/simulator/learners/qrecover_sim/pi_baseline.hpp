// A PI controller on the combined angle: what a user would pick instead of learning, and the
// yardstick for tracking quality. It sees the same reported pose the learner sees.
#pragma once

#include "qrecover/action/action_set.hpp"
#include "qrecover/action/feed_forward.hpp"
#include "qrecover/error.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/geometry/combined_angle.hpp"
#include "qrecover/robot/robot_io.hpp"
#include "qrecover/training/episode_record.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>

namespace qrecover::sim {

/// turn rate = kp * a + ki * integral(a dt) on top of the path's feed-forward, a the combined angle
/// (rad), limited to
/// +-limit_deg_s. Gains tuned once on a grid (docs/metrics.md) at 0.2 m/s and a 0.2 s period,
/// bias -10 deg/s: the pair that also stays accurate with one period of latency.
struct PiGains {
  double kp = 2.0;  ///< 1/s
  double ki = 4.0;  ///< 1/s^2
  double limit_deg_s = 50.0;

  void validate() const {
    require_parameter(std::isfinite(kp) && kp >= 0.0, "PiGains.kp", kp, "must be >= 0");
    require_parameter(std::isfinite(ki) && ki >= 0.0, "PiGains.ki", ki, "must be >= 0");
    require_parameter(std::isfinite(limit_deg_s) && limit_deg_s > 0.0, "PiGains.limit_deg_s",
                      limit_deg_s, "must be > 0");
  }
};

/// Discrete PI with conditional-integration anti-windup: the integral only moves when the
/// output is not saturated, or when the new error would pull it out of saturation.
class PiController {
public:
  PiController(PiGains gains, double period_s) : gains_(gains), period_s_(period_s) {
    gains_.validate();
    require_parameter(std::isfinite(period_s) && period_s > 0.0, "PiController.period_s", period_s,
                      "must be > 0");
    limit_ = deg_to_rad(gains_.limit_deg_s);
  }

  void reset() noexcept { integral_ = 0.0; }

  /// Turn rate (rad/s) for combined angle `a` (rad).
  double update(double a) noexcept {
    const double candidate = integral_ + a * period_s_;
    const double unclamped = gains_.kp * a + gains_.ki * candidate;
    const bool saturated = std::fabs(unclamped) > limit_;
    // Integrate unless that drives the output further into the limit.
    if (!saturated || unclamped * a < 0.0) {
      integral_ = candidate;
    }
    const double out = gains_.kp * a + gains_.ki * integral_;
    return std::clamp(out, -limit_, limit_);
  }

  double integral() const noexcept { return integral_; }
  const PiGains& gains() const noexcept { return gains_; }

private:
  PiGains gains_;
  double period_s_;
  double limit_ = 0.0;
  double integral_ = 0.0;
};

struct PiEpisodeSettings {
  double speed_m_s = 0.2;
  double period_s = 0.2;
  double episode_length_m = 4.0;
  std::size_t max_steps = 300;
  CombinedAngle angle{};
  PassCriterion pass{};
};

/// Drives one episode on `robot` with the PI controller; the summary uses the same
/// cross-track statistics and pass rule as the trainer's evaluations. `on_step(pose,
/// cross_track, turn_rate)` sees every step (no allocation here).
template <class Robot, class PathT, class OnStep>
EpisodeSummary run_pi_episode(Robot& robot, const PathT& path, PiController& pi,
                              const PiEpisodeSettings& s, std::size_t episode_index,
                              OnStep&& on_step) {
  static_assert(check_robot_io<Robot>());
  EpisodeSummary summary;
  summary.index = episode_index;
  summary.mode = EpisodeMode::evaluate;
  pi.reset();
  if (!robot.begin_episode(EpisodeStart{episode_index, EpisodeMode::evaluate})) {
    return summary;
  }
  const double goal = std::min(s.episode_length_m, static_cast<double>(path.length()));
  CrossTrackStats stats;
  stats.reset(s.pass, goal);
  summary.end = EpisodeEnd::truncated;
  std::optional<Pose2D> pose = robot.pose();
  if (pose) {
    summary.start_pose = *pose;
  }
  for (std::size_t step = 0; step < s.max_steps; ++step) {
    if (!pose || !is_finite(*pose)) {
      summary.end = EpisodeEnd::aborted;
      break;
    }
    const PathError at = path.project(*pose);
    const double turn = pi.update(s.angle(at));
    // The same feed-forward as the learner's commands: the PI corrects on top of it.
    robot.command(with_feed_forward(
        VelocityCommand{s.speed_m_s, turn},
        feed_forward_curvature(path, *pose, at, std::fabs(s.speed_m_s) * s.period_s)));
    if (!robot.wait_for_tick()) {
      summary.end = EpisodeEnd::aborted;
      break;
    }
    pose = robot.pose();
    if (!pose || !is_finite(*pose)) {
      summary.end = EpisodeEnd::aborted;
      break;
    }
    const PathError e = path.project(*pose);
    ++summary.steps;
    summary.progress_m = e.progress;
    stats.add(e.cross_track, e.progress);
    on_step(*pose, e.cross_track, turn);
    if (e.progress >= goal) {
      summary.end = EpisodeEnd::terminated;
      break;
    }
  }
  robot.command(stop_command);
  stats.write(summary);
  return summary;
}

template <class Robot, class PathT>
EpisodeSummary run_pi_episode(Robot& robot, const PathT& path, PiController& pi,
                              const PiEpisodeSettings& s, std::size_t episode_index = 0) {
  return run_pi_episode(robot, path, pi, s, episode_index, [](const Pose2D&, double, double) {});
}

}  // namespace qrecover::sim
