// A lane the robot keeps while it learns: a shield between the learner and the robot (safe RL
// by shielding, Alshiekh et al., AAAI 2018). Before a command is sent, the shield predicts where
// it takes the robot: through the commands still in flight, then the command for one period,
// then a recovery back toward the path, with the trainer's nominal model of the base plus the
// turn-rate damage measured so far. A command after which even that recovery would leave the
// lane is replaced by the allowed action closest to it; the learner learns from what was sent,
// and is told the refused action as one that leaves the lane (the paper's punishment).
#pragma once

#include "qrecover/action/command_trim.hpp"
#include "qrecover/error.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/geometry/arc.hpp"
#include "qrecover/geometry/combined_angle.hpp"
#include "qrecover/geometry/pose.hpp"
#include "qrecover/robot/command_latency.hpp"
#include "qrecover/state/observation.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>

namespace qrecover {

struct LaneParams {
  /// While the trainer drives, |cross-track| stays within this (m); 0: no lane.
  double half_width_m = 0.0;
  /// Kept free inside the lane for what the prediction cannot know: pose and turn noise, a
  /// damage that moves (m).
  double margin_m = 0.01;
  /// The longest the recovery is followed (s); it ends earlier, once it has turned the robot back.
  double horizon_s = 6.0;
  /// How far the measured turn-rate damage may be off (rad/s), either way: a command must be safe
  /// at both ends. Before any measurement, `unknown_damage_rad_s`; after n samples it shrinks as
  /// 1 / (n + 1) toward `damage_uncertainty_rad_s`, what turn noise and a motor ratio (a damage
  /// that depends on the command) leave.
  double damage_uncertainty_rad_s = deg_to_rad(2.0);
  double unknown_damage_rad_s = deg_to_rad(30.0);
  /// While training, a refused action is learnt as a step that leaves the lane (ending the
  /// episode there): its value falls and its count rises, so an explorer that tries every action
  /// moves on instead of asking for it again, and the greedy policy does not pick it.
  bool learn_refusals = true;

  bool enabled() const noexcept { return half_width_m > 0.0; }

  void validate() const {
    require_parameter(std::isfinite(half_width_m) && half_width_m >= 0.0, "LaneParams.half_width_m",
                      half_width_m, "must be >= 0 (0: no lane)");
    require_parameter(
        std::isfinite(margin_m) && margin_m >= 0.0 && (!enabled() || margin_m < half_width_m),
        "LaneParams.margin_m", margin_m, "must be >= 0 and below half_width_m");
    require_parameter(std::isfinite(horizon_s) && horizon_s > 0.0 && horizon_s <= 60.0,
                      "LaneParams.horizon_s", horizon_s, "must be in (0, 60]");
    require_parameter(std::isfinite(damage_uncertainty_rad_s) && damage_uncertainty_rad_s >= 0.0,
                      "LaneParams.damage_uncertainty_rad_s", damage_uncertainty_rad_s,
                      "must be >= 0");
    require_parameter(std::isfinite(unknown_damage_rad_s) && unknown_damage_rad_s >= 0.0,
                      "LaneParams.unknown_damage_rad_s", unknown_damage_rad_s, "must be >= 0");
  }
};

/// The turn rate the robot adds to every command, measured: each period's observed yaw change
/// against the nominal turn of the commands that acted in it. The plain mean of the first
/// samples (an estimate within a second), then a moving average that follows a change.
class TurnDamageEstimate {
public:
  static constexpr std::size_t averaged_samples = 5;

  /// A period ended at `yaw` (rad); its commands turned the robot `nominal_turn_rad` and, unless
  /// it stood still (no sample then: a base at rest does not show its damage), moved it.
  void observe(double yaw, double nominal_turn_rad, double period_s, bool moved) noexcept {
    if (has_yaw_ && moved) {
      const double sample = (wrap_angle(yaw - last_yaw_) - nominal_turn_rad) / period_s;
      samples_ += samples_ < max_counted ? 1 : 0;
      const std::size_t weight = std::min(samples_, averaged_samples);
      rate_rad_s_ += (sample - rate_rad_s_) / static_cast<double>(weight);
    }
    last_yaw_ = yaw;
    has_yaw_ = true;
  }
  /// The next yaw starts a new series (after a gap in the poses).
  void break_series() noexcept { has_yaw_ = false; }
  /// A series starts at `yaw` (an episode's first pose).
  void restart(double yaw) noexcept {
    last_yaw_ = yaw;
    has_yaw_ = true;
  }

  double rate_rad_s() const noexcept { return rate_rad_s_; }
  /// Samples taken (counted up to a million).
  std::size_t samples() const noexcept { return samples_; }

private:
  static constexpr std::size_t max_counted = 1000000;
  double rate_rad_s_ = 0.0;
  double last_yaw_ = 0.0;
  std::size_t samples_ = 0;
  bool has_yaw_ = false;
};

/// What the shield let through.
struct ShieldDecision {
  std::size_t action = 0;
  bool overridden = false;  ///< the chosen action would have left the lane
};

/// The shield. The trainer tells it every period's motion (observe) and asks before every
/// command (check).
class LaneShield {
public:
  /// The recovery the prediction assumes: turn rate per radian of combined angle (1/s).
  static constexpr double recovery_gain = 2.5;
  /// The recovery has turned the robot back once it came nearer the path this many periods in a
  /// row.
  static constexpr std::size_t settled_periods = 2;

  LaneShield() = default;
  LaneShield(const LaneParams& params, const CombinedAngle& angle)
      : params_(params), angle_(angle) {
    params_.validate();
  }

  bool enabled() const noexcept { return params_.enabled(); }
  const LaneParams& params() const noexcept { return params_; }
  const TurnDamageEstimate& damage() const noexcept { return damage_; }

  /// A period ended at `pose`; the base model says the commands that acted in it did `motion`.
  void observe(const Pose2D& pose, const NominalBase::PeriodMotion& motion,
               double period_s) noexcept {
    damage_.observe(pose.yaw, motion.turn_rad, period_s, motion.distance_m > 0.0);
  }
  /// No pose came: the next one starts a new series.
  void break_series() noexcept { damage_.break_series(); }
  /// An episode starts at `pose`.
  void start(const Pose2D& pose) noexcept { damage_.restart(pose.yaw); }

  /// `chosen` if the robot at `pose` (the base model `base`, the commands in flight `sent`) can
  /// send it and still recover within the lane; else the allowed action whose turn rate is
  /// closest to it; when none is allowed, the one predicted to stay nearest the path.
  template <class Actions, class PathT, std::size_t Capacity>
  ShieldDecision check(const Pose2D& pose, const PathT& path, const NominalBase& base,
                       const CommandHistory<Capacity>& sent, const Actions& actions,
                       const CommandTrim& trim, std::size_t chosen) const {
    const double allowed = params_.half_width_m - params_.margin_m;
    const Start start = in_flight(pose, base, sent);
    if (peak(start, path, base, actions, trim, chosen, allowed) <= allowed) {
      return {chosen, false};
    }
    std::optional<std::size_t> closest;
    for (std::size_t a = 0; a < actions.size(); ++a) {
      if (a == chosen || peak(start, path, base, actions, trim, a, allowed) > allowed) {
        continue;
      }
      if (!closest || turn_gap(actions, a, chosen) < turn_gap(actions, *closest, chosen)) {
        closest = a;
      }
    }
    if (closest) {
      return {*closest, true};
    }
    constexpr double follow_all = std::numeric_limits<double>::infinity();
    std::size_t nearest = chosen;
    double nearest_peak = follow_all;
    for (std::size_t a = 0; a < actions.size(); ++a) {
      const double reach = peak(start, path, base, actions, trim, a, follow_all);
      if (reach < nearest_peak) {
        nearest = a;
        nearest_peak = reach;
      }
    }
    return {nearest, nearest != chosen};
  }

  /// What leaving the lane looks like from `at`: on the lane's edge on the robot's side of the
  /// path, heading square out of it, `refused` just commanded. A real observation, so that any
  /// reward and any state encoder judge it as they judge the robot.
  Observation leaving(const Observation& at, std::size_t refused) const noexcept {
    Observation out = at;
    const double side = at.error.cross_track >= 0.0 ? 1.0 : -1.0;
    out.error.cross_track = side * params_.half_width_m;
    out.error.heading_error = side * 0.5 * pi;
    out.pose.yaw = wrap_angle(at.error.path_heading + out.error.heading_error);
    out.combined_angle = angle_(out.error);
    out.previous_action = refused;
    return out;
  }

private:
  /// Where the next command starts to act, and the velocity the base has reached then.
  struct Start {
    Pose2D pose;
    VelocityCommand velocity;
  };

  template <class Actions>
  static double turn_gap(const Actions& actions, std::size_t a, std::size_t b) noexcept {
    return std::fabs(actions[a].angular - actions[b].angular);
  }

  /// Holds the command `to` for `dt` s from the commanded velocity `from`, under the base's
  /// limits, moving `pose`: the base ramps what it is told, and the damage turns the robot on
  /// top. Coarser pieces than the trainer's prediction: a bound followed for seconds.
  static VelocityCommand drive(const NominalBase& base, const VelocityCommand& from,
                               const VelocityCommand& to, double dt, double damage, Pose2D& pose) {
    const auto move = [&pose, damage](double v, double w, double h) noexcept {
      integrate_arc(pose, v, w + damage, h);
    };
    return drive_ramped(from, to, base.limits(), dt, 0.25 * base.period_s(), move);
  }

  template <std::size_t Capacity>
  Start in_flight(Pose2D pose, const NominalBase& base,
                  const CommandHistory<Capacity>& sent) const noexcept {
    const LatencySplit& latency = base.latency();
    VelocityCommand velocity = base.velocity();
    if (latency.fraction_s > 0.0) {
      velocity = drive(base, velocity, sent.ago(latency.periods), latency.fraction_s,
                       damage_.rate_rad_s(), pose);
    }
    for (std::size_t age = latency.periods; age-- > 0;) {
      velocity = drive(base, velocity, sent.ago(age), base.period_s(), damage_.rate_rad_s(), pose);
    }
    return {pose, velocity};
  }

  /// How far the damage may be off now (LaneParams::damage_uncertainty_rad_s).
  double uncertainty() const noexcept {
    const double floor = params_.damage_uncertainty_rad_s;
    const double unknown = std::max(params_.unknown_damage_rad_s, floor);
    return floor + (unknown - floor) / static_cast<double>(damage_.samples() + 1);
  }

  /// The largest |cross-track| (m) predicted when `action` is sent from `start` and the recovery
  /// follows, at either end of the damage's uncertainty; it stops early once that exceeds
  /// `stop_above`.
  template <class Actions, class PathT>
  double peak(const Start& start, const PathT& path, const NominalBase& base,
              const Actions& actions, const CommandTrim& trim, std::size_t action,
              double stop_above) const {
    const double damage = damage_.rate_rad_s();
    const double spread = uncertainty();
    const double low =
        peak_at(damage - spread, start, path, base, actions, trim, action, stop_above);
    if (low > stop_above || spread == 0.0) {
      return low;
    }
    return std::max(low,
                    peak_at(damage + spread, start, path, base, actions, trim, action, stop_above));
  }

  template <class Actions, class PathT>
  double peak_at(double damage, Start start, const PathT& path, const NominalBase& base,
                 const Actions& actions, const CommandTrim& trim, std::size_t action,
                 double stop_above) const {
    const auto periods = static_cast<std::size_t>(std::ceil(params_.horizon_s / base.period_s()));
    double reach = 0.0;
    double last = 0.0;
    std::size_t closing = 0;  // periods in a row the robot came nearer the path
    std::size_t next = action;
    for (std::size_t period = 0; period <= periods; ++period) {
      start.velocity = drive(base, start.velocity, trim.apply(actions[next]), base.period_s(),
                             damage, start.pose);
      const PathError error = path.project(start.pose);
      const double off = std::fabs(error.cross_track);
      reach = std::max(reach, off);
      closing = off < last ? closing + 1 : 0;
      // Past the peak: the recovery has turned the robot back.
      if (reach > stop_above || closing >= settled_periods) {
        break;
      }
      last = off;
      next = recovery(error, actions, trim, damage);
    }
    return reach;
  }

  /// The action the assumed recovery sends at `error`: the one whose turn, with the damage,
  /// comes closest to turning toward the path's lookahead point at recovery_gain.
  template <class Actions>
  std::size_t recovery(const PathError& error, const Actions& actions, const CommandTrim& trim,
                       double damage) const noexcept {
    const double wanted = recovery_gain * angle_(error) - damage;
    std::size_t best = 0;
    for (std::size_t a = 1; a < actions.size(); ++a) {
      if (std::fabs(trim.apply(actions[a]).angular - wanted) <
          std::fabs(trim.apply(actions[best]).angular - wanted)) {
        best = a;
      }
    }
    return best;
  }

  LaneParams params_{};
  CombinedAngle angle_{};
  TurnDamageEstimate damage_{};
};

}  // namespace qrecover
