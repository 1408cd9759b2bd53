// Odometry corrected by late absolute fixes, composed as tf composes map -> odom -> base: the
// pose handed on is correction * odometry. A fix stamped at t is held against the odometry pose
// at t (a fixed-size history), so its latency does not bias it; the correction it implies is
// blended in over a time constant, so the pose moves smoothly with the odometry and the learner
// does not read a correction as a turn of its own.
#pragma once

#include "qrecover/concepts.hpp"
#include "qrecover/detail/detect.hpp"
#include "qrecover/error.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/geometry/pose.hpp"
#include "qrecover/robot/command_latency.hpp"
#include "qrecover/robot/episode_start.hpp"
#include "qrecover/robot/pose_fix.hpp"
#include "qrecover/robot/robot_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>

namespace qrecover {

/// a * b: the pose b, given in the frame a places (frame composition in the plane).
inline Pose2D compose(const Pose2D& a, const Pose2D& b) noexcept {
  const double c = std::cos(a.yaw);
  const double s = std::sin(a.yaw);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, wrap_angle(a.yaw + b.yaw)};
}

/// The frame change that undoes `a`: compose(inverse(a), a) is the identity.
inline Pose2D inverse(const Pose2D& a) noexcept {
  const double c = std::cos(a.yaw);
  const double s = std::sin(a.yaw);
  return {-c * a.x - s * a.y, s * a.x - c * a.y, wrap_angle(-a.yaw)};
}

struct FusionParams {
  /// The control period: the odometry is recorded once a period, and the blend steps with it.
  double period_s = 0.2;
  /// Time constant over which a new correction is blended in (s); 0: applied at once (the naive
  /// jump, as a tf lookup through a fresh map -> odom gives).
  double blend_time_s = 1.0;
  /// The most a blended correction moves the pose per second, in position and in yaw, however
  /// far the fix is (infinite: no cap). The blend's bound per period is this times period_s.
  double max_rate_m_s = 0.1;
  double max_rate_rad_s = deg_to_rad(10.0);

  void validate() const {
    require_parameter(std::isfinite(period_s) && period_s > 0.0, "FusionParams.period_s", period_s,
                      "must be finite and > 0");
    require_parameter(std::isfinite(blend_time_s) && blend_time_s >= 0.0,
                      "FusionParams.blend_time_s", blend_time_s,
                      "must be finite and >= 0 (0: at once)");
    require_parameter(!std::isnan(max_rate_m_s) && max_rate_m_s > 0.0, "FusionParams.max_rate_m_s",
                      max_rate_m_s, "must be > 0 (infinite: no cap)");
    require_parameter(!std::isnan(max_rate_rad_s) && max_rate_rad_s > 0.0,
                      "FusionParams.max_rate_rad_s", max_rate_rad_s,
                      "must be > 0 (infinite: no cap)");
  }

  /// The share of the remaining correction blended in per period.
  double blend_fraction() const noexcept {
    return blend_time_s > 0.0 ? -std::expm1(-period_s / blend_time_s) : 1.0;
  }
};

/// What became of a fix.
enum class FixOutcome { applied, not_finite, too_old, ahead };

/// Fixes taken and refused, by reason, since construction.
struct FixCounts {
  std::uint64_t applied = 0;
  std::uint64_t not_finite = 0;  ///< a NaN or infinite stamp or pose
  std::uint64_t too_old = 0;     ///< stamped before the oldest odometry pose kept
  std::uint64_t ahead = 0;       ///< stamped after the latest odometry pose (clocks disagree)
};

/// The fusion itself, fed by whoever owns the clock: the odometry once a period (record), the
/// fixes as they arrive (add_fix), then one blend step (blend). Capacity odometry poses are
/// kept: a fix later than (Capacity - 1) periods is refused. Nothing allocates.
template <std::size_t Capacity = 64>
class PoseFusion {
  static_assert(Capacity >= 2, "PoseFusion needs two odometry poses to place a fix between");

public:
  static constexpr std::size_t capacity = Capacity;

  explicit PoseFusion(const FusionParams& params) : params_(validated(params)) {
    fraction_ = params_.blend_fraction();
    max_step_m_ = params_.max_rate_m_s * params_.period_s;
    max_step_rad_ = params_.max_rate_rad_s * params_.period_s;
  }

  /// The longest latency a fix may have and still be placed on the odometry kept (s).
  double max_latency_s() const noexcept {
    return static_cast<double>(Capacity - 1) * params_.period_s;
  }

  /// Starts again with no correction and no odometry kept (an episode that re-zeroes the
  /// odometry onto the truth, as the simulator's does). The counts stay.
  void reset() noexcept {
    history_.clear(Stamped{});
    correction_ = Pose2D{};
    target_ = Pose2D{};
  }

  /// The odometry pose at `time_s` (later than the last recorded).
  void record(double time_s, const Pose2D& odometry) noexcept {
    history_.push(Stamped{time_s, odometry});
  }

  /// Takes a fix: the correction that puts the odometry pose at its stamp onto it becomes the
  /// target (at once without a blend).
  FixOutcome add_fix(const PoseFix& fix) noexcept { return counted(place(fix)); }

  /// Takes a correction the localizer has already placed (ROS's map -> odom: the fix times the
  /// inverse of the odometry at its stamp) as the target; refused, and counted, when not finite.
  FixOutcome add_correction(const Pose2D& correction) noexcept {
    if (!is_finite(correction)) {
      return counted(FixOutcome::not_finite);
    }
    aim_at(correction);
    return counted(FixOutcome::applied);
  }

  /// The correction becomes the target at once, without a blend: after a reset that moved the
  /// robot (placed by hand, a simulator's reset), the old correction says nothing of the new pose.
  void snap() noexcept { correction_ = target_; }

  /// One period of the blend: the corrected pose of the latest odometry moves toward the
  /// target's by the blend fraction of the way, at most max_rate x period in position and yaw.
  void blend() noexcept {
    if (history_.size() == 0) {
      return;
    }
    const Pose2D& odometry = history_.ago(0).pose;
    const Pose2D now = compose(correction_, odometry);
    const Pose2D goal = compose(target_, odometry);
    double dx = fraction_ * (goal.x - now.x);
    double dy = fraction_ * (goal.y - now.y);
    double dyaw = fraction_ * wrap_angle(goal.yaw - now.yaw);
    const double step_m = std::hypot(dx, dy);
    if (step_m > max_step_m_) {
      dx *= max_step_m_ / step_m;
      dy *= max_step_m_ / step_m;
    }
    dyaw = std::clamp(dyaw, -max_step_rad_, max_step_rad_);
    const Pose2D moved{now.x + dx, now.y + dy, wrap_angle(now.yaw + dyaw)};
    correction_ = compose(moved, inverse(odometry));
  }

  /// The corrected pose of an odometry pose: correction * odometry.
  Pose2D corrected(const Pose2D& odometry) const noexcept { return compose(correction_, odometry); }

  /// map -> odom now, and where the blend is taking it.
  const Pose2D& correction() const noexcept { return correction_; }
  const Pose2D& target() const noexcept { return target_; }
  const FixCounts& counts() const noexcept { return counts_; }
  const FusionParams& params() const noexcept { return params_; }

private:
  struct Stamped {
    double time_s = 0.0;
    Pose2D pose{};
  };

  static const FusionParams& validated(const FusionParams& p) {
    p.validate();
    return p;
  }

  FixOutcome place(const PoseFix& fix) noexcept {
    if (!std::isfinite(fix.stamp_s) || !is_finite(fix.pose)) {
      return FixOutcome::not_finite;
    }
    const std::size_t n = history_.size();
    // Stamps within a millionth of a period of a recorded time are that time.
    const double snap = 1e-6 * params_.period_s;
    if (n == 0 || fix.stamp_s < history_.ago(n - 1).time_s - snap) {
      return FixOutcome::too_old;
    }
    if (fix.stamp_s > history_.ago(0).time_s + snap) {
      return FixOutcome::ahead;
    }
    aim_at(compose(fix.pose, inverse(odometry_at(fix.stamp_s, snap))));
    return FixOutcome::applied;
  }

  /// The correction the blend heads for from now on (at once without a blend).
  void aim_at(const Pose2D& target) noexcept {
    target_ = target;
    if (fraction_ >= 1.0) {
      correction_ = target_;
    }
  }

  FixOutcome counted(FixOutcome outcome) noexcept {
    switch (outcome) {
      case FixOutcome::applied:
        ++counts_.applied;
        break;
      case FixOutcome::not_finite:
        ++counts_.not_finite;
        break;
      case FixOutcome::too_old:
        ++counts_.too_old;
        break;
      case FixOutcome::ahead:
        ++counts_.ahead;
        break;
    }
    return outcome;
  }

  /// The odometry pose at `t` within the history: linear between the two recorded around it.
  Pose2D odometry_at(double t, double snap) const noexcept {
    const std::size_t n = history_.size();
    for (std::size_t age = 0; age + 1 < n; ++age) {
      const Stamped& later = history_.ago(age);
      if (t >= later.time_s - snap) {
        return later.pose;
      }
      const Stamped& earlier = history_.ago(age + 1);
      if (t > earlier.time_s + snap) {
        const double s = (t - earlier.time_s) / (later.time_s - earlier.time_s);
        const Pose2D& a = earlier.pose;
        const Pose2D& b = later.pose;
        return {a.x + s * (b.x - a.x), a.y + s * (b.y - a.y),
                wrap_angle(a.yaw + s * wrap_angle(b.yaw - a.yaw))};
      }
    }
    return history_.ago(n - 1).pose;
  }

  FusionParams params_;
  double fraction_ = 1.0;
  double max_step_m_ = 0.0;
  double max_step_rad_ = 0.0;
  RecentValues<Stamped, Capacity> history_{};
  Pose2D correction_{};
  Pose2D target_{};
  FixCounts counts_{};
};

namespace detail {
template <class S>
using fix_poll_t = decltype(std::declval<S&>().poll(std::declval<double>()));
template <class S>
using fix_restart_t = decltype(std::declval<S&>().restart());
}  // namespace detail

/// Fails compilation for a type that is not a PoseFixSource: under C++20 through the concept,
/// under C++17 with one message per missing member.
template <QRECOVER_CONCEPT(PoseFixSource) S>
constexpr bool check_pose_fix_source() {
  static_assert(detail::is_detected_convertible_v<std::optional<PoseFix>, detail::fix_poll_t, S>,
                "PoseFixSource: the source type needs `std::optional<qrecover::PoseFix> "
                "poll(double now_s)`");
  static_assert(detail::is_detected_v<detail::fix_restart_t, S>,
                "PoseFixSource: the source type needs `void restart()`");
  return true;
}

/// A RobotIO whose pose is the robot's odometry corrected by the fixes of `Fixes`. Its clock is
/// the control periods since the episode began; begin_episode starts the fusion and the source
/// again (the robot's odometry is taken to start on the truth). Each tick takes at most
/// max_fixes_per_tick fixes from the source: one that never runs dry (a replayed log, a bug)
/// cannot hold the control loop; the rest wait for the next tick.
template <QRECOVER_CONCEPT(RobotIO) Robot, QRECOVER_CONCEPT(PoseFixSource) Fixes,
          std::size_t Capacity = 64>
class FusedRobot {
public:
  /// Enough for a 1 kHz source at a 0.2 s period; a source behind by more catches up over the
  /// next ticks.
  static constexpr std::size_t max_fixes_per_tick = 256;

  FusedRobot(Robot& robot, Fixes& fixes, const FusionParams& params)
      : robot_(robot), fixes_(fixes), fusion_(params) {
    static_assert(check_robot_io<Robot>() && check_pose_fix_source<Fixes>());
  }

  // ---- RobotIO ---------------------------------------------------------------------------
  /// The corrected pose; nullopt when the robot has none.
  std::optional<Pose2D> pose() const {
    const std::optional<Pose2D> odometry = robot_.pose();
    if (!odometry || !is_finite(*odometry)) {
      return std::nullopt;
    }
    return fusion_.corrected(*odometry);
  }
  void command(const VelocityCommand& cmd) { robot_.command(cmd); }
  bool wait_for_tick() {
    if (!robot_.wait_for_tick()) {
      return false;
    }
    ++ticks_;
    update();
    return true;
  }
  bool begin_episode(const EpisodeStart& start) {
    if (!robot_.begin_episode(start)) {
      return false;
    }
    ticks_ = 0;
    fusion_.reset();
    fixes_.restart();
    update();
    return true;
  }

  /// The robot's own optional members, when it has them: the next episode goes on from the last
  /// one's motion (a closed route's next lap), the fusion and its source going on with it; and
  /// the pose on the floor.
  template <class R = Robot, class = detail::continue_episode_t<R>>
  void continue_episode(const EpisodeStart& start) {
    robot_.continue_episode(start);
  }
  template <class R = Robot, class = detail::true_pose_t<R>>
  decltype(auto) true_pose() const {
    return robot_.true_pose();
  }

  // ---- fusion ------------------------------------------------------------------------------
  /// Seconds since the episode began on this adapter's clock.
  double time_s() const noexcept { return static_cast<double>(ticks_) * fusion_.params().period_s; }
  const PoseFusion<Capacity>& fusion() const noexcept { return fusion_; }
  Robot& robot() noexcept { return robot_; }

private:
  void update() {
    const double now = time_s();
    if (const std::optional<Pose2D> odometry = robot_.pose(); odometry && is_finite(*odometry)) {
      fusion_.record(now, *odometry);
    }
    for (std::size_t taken = 0; taken < max_fixes_per_tick; ++taken) {
      const std::optional<PoseFix> fix = fixes_.poll(now);
      if (!fix) {
        break;
      }
      fusion_.add_fix(*fix);
    }
    fusion_.blend();
  }

  Robot& robot_;
  Fixes& fixes_;
  PoseFusion<Capacity> fusion_;
  std::size_t ticks_ = 0;
};

}  // namespace qrecover
