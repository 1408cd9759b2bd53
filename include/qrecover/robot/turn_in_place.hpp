// Turning on the spot to a heading on a damaged robot whose commands act late, and the line a
// shuttle (reset-free training) drives back after its turn.
//
// Each control period the controller reads the heading and returns the command to send:
//   correction  c, the learned offset between the turn rate commanded and the one measured
//               (bias, motor ratio): an average of the measured offset, bounded (anti-windup),
//               updated only over periods in which the robot was driven; it is integral action
//               on the prediction error, so the turn closes under a constant bias
//   prediction  the heading at which the next command starts to act: the heading now plus
//               what the commands still in flight turn (each at its rate plus c)
//   command     rate = clamp(gain x predicted error, +-max_rate) wanted, sent as rate - c
//               (clamped to max_command): slows near the target, no overshoot from latency
//   arrival     the measured and predicted errors within tolerance and the measured rate below
//               settle_rate for settle_s; the timeout gives up. Both end with stop_command.
//   with pose   begun with the pose (not only the heading): the robot comes to rest first (stop
//               until the commands in flight and rest_s have passed: a turn begun while it
//               still rolls sweeps an arc) and last (done() once the turn's own commands in
//               flight have acted: what drives next starts from rest); between, a forward
//               speed holds it where it rests, the mean of the positions reported since (white
//               pose noise averages out), or at the point of a line nearest it (begin_held_on:
//               the offset from the line is driven off while the heading sweeps across it).
//               Unequal motors move a turning robot along its heading (a 0.9 motor: about
//               1.7 cm sideways over a half turn on a Magni), the one direction the base can
//               drive.
// No allocation and no virtual call: the commands sent live in a fixed CommandHistory.
#pragma once

#include "qrecover/action/action_set.hpp"
#include "qrecover/enum_names.hpp"
#include "qrecover/error.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/geometry/path.hpp"
#include "qrecover/geometry/pose.hpp"
#include "qrecover/robot/command_latency.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>

#include <fmt/format.h>

namespace qrecover {

/// The heading a shuttle turns to at the end of `line`: the opposite one.
inline double heading_back(const StraightLine& line) noexcept {
  return wrap_angle(line.heading() + pi);
}

/// The line a shuttle drives back after turning at `pose`: through the foot of the pose on
/// `line`, along the opposite heading (the robot starts where it ended up, off the line).
inline StraightLine line_back(const StraightLine& line, const Pose2D& pose) {
  return {line.point_at(line.project(pose).progress), heading_back(line)};
}

struct TurnInPlaceParams {
  double max_rate_rad_s = 0.6;        ///< fastest turn wanted (the measured rate)
  double max_command_rad_s = 2.0;     ///< largest turn rate sent (the robot's limit)
  double gain_per_s = 1.5;            ///< wanted rate per radian of predicted heading error
  double correction_gain = 0.3;       ///< share of a period's measured offset learned, (0, 1]
  double max_correction_rad_s = 1.0;  ///< bound on the learned offset (anti-windup)
  double tolerance_rad = 0.05;        ///< arrived: heading error within this
  double settle_rate_rad_s = 0.15;    ///< arrived: measured turn rate below this
  double settle_s = 0.4;              ///< arrived: both held this long
  double timeout_s = 30.0;            ///< gives up after this long
  double period_s = 0.2;              ///< control period
  double latency_s = 0.0;             ///< how late commands act
  double rest_s = 0.3;                ///< with pose: at rest this long past the latency, both ends
  double hold_gain_per_s = 2.0;       ///< with pose: forward speed per metre from the rest point
  double max_hold_speed_m_s = 0.05;   ///< with pose: fastest forward speed sent

  void validate() const {
    const auto positive = [](double v, const char* field) {
      require_parameter(std::isfinite(v) && v > 0.0, field, v, "must be finite and > 0");
    };
    positive(max_rate_rad_s, "TurnInPlaceParams.max_rate_rad_s");
    positive(max_command_rad_s, "TurnInPlaceParams.max_command_rad_s");
    positive(gain_per_s, "TurnInPlaceParams.gain_per_s");
    positive(max_correction_rad_s, "TurnInPlaceParams.max_correction_rad_s");
    positive(tolerance_rad, "TurnInPlaceParams.tolerance_rad");
    positive(settle_rate_rad_s, "TurnInPlaceParams.settle_rate_rad_s");
    positive(timeout_s, "TurnInPlaceParams.timeout_s");
    positive(period_s, "TurnInPlaceParams.period_s");
    require_parameter(std::isfinite(rest_s) && rest_s >= 0.0, "TurnInPlaceParams.rest_s", rest_s,
                      "must be finite and >= 0");
    require_parameter(std::isfinite(hold_gain_per_s) && hold_gain_per_s >= 0.0,
                      "TurnInPlaceParams.hold_gain_per_s", hold_gain_per_s,
                      "must be finite and >= 0 (0: no hold)");
    require_parameter(std::isfinite(max_hold_speed_m_s) && max_hold_speed_m_s >= 0.0,
                      "TurnInPlaceParams.max_hold_speed_m_s", max_hold_speed_m_s,
                      "must be finite and >= 0");
    require_parameter(
        std::isfinite(correction_gain) && correction_gain >= 0.0 && correction_gain <= 1.0,
        "TurnInPlaceParams.correction_gain", correction_gain, "must be in [0, 1]");
    require_parameter(std::isfinite(settle_s) && settle_s >= 0.0, "TurnInPlaceParams.settle_s",
                      settle_s, "must be finite and >= 0");
    require_parameter(tolerance_rad < pi, "TurnInPlaceParams.tolerance_rad", tolerance_rad,
                      "must be < pi");
    require_parameter(std::isfinite(latency_s) && latency_s >= 0.0, "TurnInPlaceParams.latency_s",
                      latency_s, "must be finite and >= 0");
  }
};

enum class TurnStatus { turning, arrived, timed_out };

inline constexpr KindName<TurnStatus> turn_status_names[] = {{TurnStatus::turning, "turning"},
                                                             {TurnStatus::arrived, "arrived"},
                                                             {TurnStatus::timed_out, "timed out"}};
inline constexpr const auto& names_of(TurnStatus /*tag*/) noexcept { return turn_status_names; }
inline const char* to_string(TurnStatus s) noexcept { return kind_name(s); }

/// Capacity: commands remembered; the latency may span at most Capacity - 2 periods.
template <std::size_t Capacity = 32>
class TurnInPlace {
  static_assert(Capacity >= 3, "TurnInPlace needs room for the latency and two periods");

public:
  /// Longest latency the prediction covers, in control periods.
  static constexpr std::size_t max_latency_periods = Capacity - 2;

  explicit TurnInPlace(const TurnInPlaceParams& params) : params_(validated(params)) {
    latency_ = LatencySplit::of(params_.latency_s, params_.period_s);
    settle_steps_ = static_cast<std::size_t>(std::ceil(params_.settle_s / params_.period_s - 1e-9));
    rest_steps_ = latency_.periods_to_act() +
                  static_cast<std::size_t>(std::ceil(params_.rest_s / params_.period_s - 1e-9));
    timeout_steps_ =
        static_cast<std::size_t>(std::ceil(params_.timeout_s / params_.period_s - 1e-9));
  }

  /// Starts a turn to `target_yaw` from rest. The learned correction is kept: the damage that
  /// slowed the last turn is still there.
  void begin(double target_yaw) noexcept {
    holding_ = false;
    resting_ = 0;
    ending_ = 0;
    target_ = wrap_angle(target_yaw);
    sent_.clear();
    status_ = TurnStatus::turning;
    steps_ = 0;
    settled_ = 0;
    has_last_ = false;
    rate_ = 0.0;
  }

  /// Starts a turn to `target_yaw` stepped with step(const Pose2D&): the robot may still be
  /// moving; it comes to rest, then turns held where it rests.
  void begin_held(double target_yaw) noexcept {
    begin(target_yaw);
    holding_ = true;
    resting_ = rest_steps_;
    held_samples_ = 0;
    onto_.reset();
  }

  /// begin_held, held at the point of `line` nearest where the robot rests: its offset from the
  /// line, which the base cannot drive sideways, is driven off while the heading sweeps across
  /// it (a shuttle's turn ends on its line, not wherever the last leg left it, as near the edge
  /// of a lane as it came).
  void begin_held_on(double target_yaw, const StraightLine& line) noexcept {
    begin_held(target_yaw);
    onto_ = line;
  }

  /// Forgets the learned correction (another robot, repaired damage).
  void reset_correction() noexcept { correction_ = 0.0; }

  /// One control period: the heading measured now gives the command to send now. stop_command
  /// once the turn has arrived or timed out.
  VelocityCommand step(double yaw) noexcept { return step(yaw, 0.0); }

  /// step(yaw) after begin_held(): stop until the robot rests, then turn with the forward
  /// speed that holds it at the rest point (its offset along the heading, fed back).
  VelocityCommand step(const Pose2D& pose) noexcept {
    if (!holding_) {
      return step(pose.yaw);
    }
    if (resting_ > 0) {
      --resting_;
      return stopped();
    }
    if (status_ != TurnStatus::turning && ending_ > 0) {
      --ending_;
      return stopped();
    }
    ++held_samples_;
    const double weight = 1.0 / static_cast<double>(held_samples_);
    hold_at_.x += weight * (pose.x - hold_at_.x);
    hold_at_.y += weight * (pose.y - hold_at_.y);
    const Point2D at =
        onto_ ? onto_->point_at(onto_->project({hold_at_.x, hold_at_.y, 0.0}).progress) : hold_at_;
    const double ahead =
        (pose.x - at.x) * std::cos(pose.yaw) + (pose.y - at.y) * std::sin(pose.yaw);
    return step(pose.yaw, std::clamp(-params_.hold_gain_per_s * ahead, -params_.max_hold_speed_m_s,
                                     params_.max_hold_speed_m_s));
  }

  TurnStatus status() const noexcept { return status_; }
  /// Arrived or timed out, and (begun with the pose) come to rest after.
  bool done() const noexcept { return status_ != TurnStatus::turning && ending_ == 0; }
  /// Control periods stepped since begin().
  std::size_t steps() const noexcept { return steps_; }
  /// The learned offset: measured turn rate minus commanded (rad/s).
  double correction_rad_s() const noexcept { return correction_; }
  double target() const noexcept { return target_; }
  const TurnInPlaceParams& params() const noexcept { return params_; }

private:
  VelocityCommand step(double yaw, double linear) noexcept {
    if (status_ != TurnStatus::turning) {
      return stop_command;
    }
    if (has_last_) {
      // The commands that acted over the last period: [-T, 0] from now.
      const Turn last = turn_between(-params_.period_s, 0.0, 0.0);
      const double measured = wrap_angle(yaw - last_yaw_);
      rate_ = measured / params_.period_s;
      if (last.driven) {
        const double offset = (measured - last.angle) / params_.period_s;
        correction_ += params_.correction_gain * (offset - correction_);
        correction_ =
            std::clamp(correction_, -params_.max_correction_rad_s, params_.max_correction_rad_s);
      }
    }
    last_yaw_ = yaw;
    has_last_ = true;
    ++steps_;
    const double error = wrap_angle(target_ - yaw);
    const double predicted_error =
        wrap_angle(error - turn_between(0.0, params_.latency_s, correction_).angle);
    const bool settled = std::fabs(error) <= params_.tolerance_rad &&
                         std::fabs(predicted_error) <= params_.tolerance_rad &&
                         std::fabs(rate_) <= params_.settle_rate_rad_s;
    settled_ = settled ? settled_ + 1 : 0;
    if (settled && settled_ > settle_steps_) {
      return finish(TurnStatus::arrived);
    }
    if (steps_ > timeout_steps_) {
      return finish(TurnStatus::timed_out);
    }
    const double wanted = std::clamp(params_.gain_per_s * predicted_error, -params_.max_rate_rad_s,
                                     params_.max_rate_rad_s);
    const VelocityCommand c{linear, std::clamp(wanted - correction_, -params_.max_command_rad_s,
                                               params_.max_command_rad_s)};
    sent_.push(c);
    return c;
  }

  struct Turn {
    double angle = 0.0;
    bool driven = true;  ///< no stop command acted in the interval
  };

  static const TurnInPlaceParams& validated(const TurnInPlaceParams& p) {
    p.validate();
    require_parameter(
        LatencySplit::of(p.latency_s, p.period_s).periods <= max_latency_periods,
        "TurnInPlaceParams.latency_s", p.latency_s,
        fmt::format("must be at most {} control periods of {} s", max_latency_periods, p.period_s));
    return p;
  }

  /// What the commands sent turn over [a, b] seconds from now (-T <= a < b <= latency), each
  /// at its rate plus `correction`: the one sent `age` ticks ago acts over
  /// [L - (age + 1) T, L - age T]; a stop command leaves the robot still.
  Turn turn_between(double a, double b, double correction) const noexcept {
    Turn t;
    const double period = params_.period_s;
    for (std::size_t age = 0; age < Capacity; ++age) {
      const double hi = params_.latency_s - static_cast<double>(age) * period;
      const double lo = hi - period;
      if (hi <= a) {
        break;
      }
      const double overlap = std::min(hi, b) - std::max(lo, a);
      if (overlap <= 1e-12) {
        continue;
      }
      const VelocityCommand& c = sent_.ago(age);
      if (c == stop_command) {
        t.driven = false;
      } else {
        t.angle += (c.angular + correction) * overlap;
      }
    }
    return t;
  }

  VelocityCommand finish(TurnStatus status) noexcept {
    status_ = status;
    ending_ = holding_ ? rest_steps_ : 0;
    return stopped();
  }

  VelocityCommand stopped() noexcept {
    sent_.push(stop_command);
    return stop_command;
  }

  TurnInPlaceParams params_;
  LatencySplit latency_{};
  std::size_t settle_steps_ = 0;
  std::size_t timeout_steps_ = 0;
  CommandHistory<Capacity> sent_;
  double target_ = 0.0;
  double correction_ = 0.0;
  double last_yaw_ = 0.0;
  double rate_ = 0.0;
  bool has_last_ = false;
  std::size_t rest_steps_ = 0;
  bool holding_ = false;
  std::size_t resting_ = 0;  ///< periods still to stop before turning
  std::size_t ending_ = 0;   ///< periods still to stop after it
  Point2D hold_at_{};
  std::optional<StraightLine> onto_;  ///< begin_held_on's line
  std::size_t held_samples_ = 0;
  TurnStatus status_ = TurnStatus::arrived;
  std::size_t steps_ = 0;
  std::size_t settled_ = 0;
};

}  // namespace qrecover
