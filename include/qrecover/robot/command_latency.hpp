// Commands that act late: how a latency splits into control periods, the recent commands, and
// the pose they will still move the robot to (model-based prediction with nominal kinematics,
// and with the base's acceleration limits when they are known).
#pragma once

#include "qrecover/action/action_set.hpp"
#include "qrecover/geometry/arc.hpp"
#include "qrecover/geometry/pose.hpp"
#include "qrecover/robot/velocity_ramp.hpp"

#include <array>
#include <cmath>
#include <cstddef>

namespace qrecover {

/// A latency of L seconds at period T is k = floor(L / T) whole periods and f = L - k T.
struct LatencySplit {
  std::size_t periods = 0;  ///< k
  double fraction_s = 0.0;  ///< f, in [0, T)

  /// Latencies within 1e-9 periods of a whole number are that number, so k T computed in floating
  /// point gives exactly k whole periods, never k - 1 and almost a whole period.
  static LatencySplit of(double latency_s, double period_s) noexcept {
    constexpr double snap = 1e-9;
    const double whole = std::floor(latency_s / period_s + snap);
    const double fraction_s = latency_s - whole * period_s;
    return {static_cast<std::size_t>(whole), fraction_s > snap * period_s ? fraction_s : 0.0};
  }

  bool none() const noexcept { return periods == 0 && fraction_s == 0.0; }
  /// The latency again, k T + f (s).
  double seconds(double period_s) const noexcept {
    return static_cast<double>(periods) * period_s + fraction_s;
  }
  /// Control periods until a command sent now has acted entirely: ceil(L / T).
  std::size_t periods_to_act() const noexcept { return periods + (fraction_s > 0.0 ? 1 : 0); }
};

/// The last Capacity values pushed, newest first, in fixed storage: pushing never allocates.
/// Ages beyond what was pushed since clear() read as the fill value.
template <class T, std::size_t Capacity>
class RecentValues {
  static_assert(Capacity >= 1, "RecentValues needs room for one value");

public:
  static constexpr std::size_t capacity = Capacity;

  explicit RecentValues(const T& fill = T{}) noexcept { clear(fill); }

  void clear(const T& fill) noexcept {
    buffer_.fill(fill);
    head_ = 0;
    size_ = 0;
  }

  void push(const T& latest) noexcept {
    head_ = head_ == 0 ? Capacity - 1 : head_ - 1;
    buffer_[head_] = latest;
    size_ += size_ < Capacity ? 1 : 0;
  }

  /// The value pushed `age` pushes ago (0: the latest); age < Capacity.
  const T& ago(std::size_t age) const noexcept {
    const std::size_t i = head_ + age;
    return buffer_[i < Capacity ? i : i - Capacity];
  }

  /// Values pushed since clear(), at most Capacity.
  std::size_t size() const noexcept { return size_; }

private:
  std::array<T, Capacity> buffer_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

/// The last Capacity commands sent, newest first; stop_command stands for any not yet sent (a
/// robot at rest).
template <std::size_t Capacity>
class CommandHistory : public RecentValues<VelocityCommand, Capacity> {
public:
  CommandHistory() noexcept : RecentValues<VelocityCommand, Capacity>(stop_command) {}
  void clear() noexcept { RecentValues<VelocityCommand, Capacity>::clear(stop_command); }
};

/// Where the commands still in flight take `pose`, under nominal kinematics (each command an exact
/// arc; no damage, no acceleration limits): the pose at which the next command starts to act.
///
/// With latency k T + f, the commands sent before now act for the next k T + f seconds: the one
/// sent k pushes ago for its last f seconds, then each newer one for a whole period T. `history`
/// must hold at least k + 1 commands.
template <std::size_t Capacity>
Pose2D predict_pose(Pose2D pose, const CommandHistory<Capacity>& history, const LatencySplit& split,
                    double period_s) noexcept {
  if (split.fraction_s > 0.0) {
    const VelocityCommand& oldest = history.ago(split.periods);
    integrate_arc(pose, oldest.linear, oldest.angular, split.fraction_s);
  }
  for (std::size_t age = split.periods; age-- > 0;) {
    const VelocityCommand& c = history.ago(age);
    integrate_arc(pose, c.linear, c.angular, period_s);
  }
  return pose;
}

/// The robot as the learner models it: nominal kinematics, the latency and the acceleration
/// limits it is told. With limits a command does not act at once even after the latency: the base
/// ramps toward it from the velocity it has reached, so the model follows that velocity period by
/// period (advance) and predicts through the commands in flight from it (predict). Without limits
/// it is predict_pose.
class NominalBase {
public:
  /// Longest piece of a ramp (s).
  static constexpr double ramp_substep_s = 0.01;

  NominalBase() = default;
  NominalBase(const LatencySplit& latency, double period_s,
              const AccelerationLimits& limits) noexcept
      : latency_(latency), period_s_(period_s), limits_(limits) {}

  /// At rest, as an episode starts.
  void reset() noexcept { velocity_ = stop_command; }

  /// What the commands that acted in a period moved the robot, nominally.
  struct PeriodMotion {
    double distance_m = 0.0;
    double turn_rad = 0.0;
  };

  /// One control period has passed since the last call: the velocity the base reached under the
  /// commands that acted in it, and, given `motion`, how far they moved it. `sent` must hold at
  /// least latency periods + 2 commands.
  template <std::size_t Capacity>
  void advance(const CommandHistory<Capacity>& sent, PeriodMotion* motion = nullptr) noexcept {
    static_assert(Capacity >= 2, "the period just ended needs two commands");
    // Over the period just ended the command sent k + 1 periods before its start acted for its
    // last f seconds, then the one sent k periods before for the rest.
    const std::size_t k = latency_.periods;
    const double f = latency_.fraction_s;
    if (motion != nullptr) {
      *motion = PeriodMotion{};
    }
    const auto add = [motion](double v, double w, double h) noexcept {
      if (motion != nullptr) {
        motion->distance_m += v * h;
        motion->turn_rad += w * h;
      }
    };
    if (limits_.none()) {
      add(sent.ago(k + 1).linear, sent.ago(k + 1).angular, f);
      add(sent.ago(k).linear, sent.ago(k).angular, period_s_ - f);
      return;
    }
    if (f > 0.0) {
      velocity_ = drive_ramped(velocity_, sent.ago(k + 1), limits_, f, ramp_substep_s, add);
    }
    velocity_ = drive_ramped(velocity_, sent.ago(k), limits_, period_s_ - f, ramp_substep_s, add);
  }

  /// Where the commands in flight take `pose` (the pose at which the next command starts to act).
  template <std::size_t Capacity>
  Pose2D predict(Pose2D pose, const CommandHistory<Capacity>& sent) const noexcept {
    if (limits_.none()) {
      return predict_pose(pose, sent, latency_, period_s_);
    }
    const auto move = [&pose](double v, double w, double h) noexcept {
      integrate_arc(pose, v, w, h);
    };
    VelocityCommand velocity = velocity_;
    if (latency_.fraction_s > 0.0) {
      velocity = drive_ramped(velocity, sent.ago(latency_.periods), limits_, latency_.fraction_s,
                              ramp_substep_s, move);
    }
    for (std::size_t age = latency_.periods; age-- > 0;) {
      velocity = drive_ramped(velocity, sent.ago(age), limits_, period_s_, ramp_substep_s, move);
    }
    return pose;
  }

  /// The velocity the model says the base moves at now.
  const VelocityCommand& velocity() const noexcept { return velocity_; }
  const LatencySplit& latency() const noexcept { return latency_; }
  double period_s() const noexcept { return period_s_; }
  const AccelerationLimits& limits() const noexcept { return limits_; }

private:
  LatencySplit latency_{};
  double period_s_ = 0.2;
  AccelerationLimits limits_{};
  VelocityCommand velocity_ = stop_command;
};

}  // namespace qrecover
