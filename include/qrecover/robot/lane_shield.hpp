// A lane the robot keeps while it learns: a shield between the learner and the robot (safe RL
// by shielding, Alshiekh et al., AAAI 2018). Before a command is sent, the shield predicts where
// it takes the robot: through the commands still in flight, then the command for one period,
// then a recovery back toward the path, with the trainer's nominal model of the base (at the
// latency that explains the yaw best: LatencyFit) plus the turn-rate damage measured so far (and
// how far it may be off, at the turn rates measured and at others), from the reported position
// smoothed against its noise. A command after which even that recovery would leave the lane is
// replaced by the allowed action closest to it; the learner learns from what was sent, and is
// told the refused action as one that leaves the lane (the paper's punishment). What it measures
// of the robot (the damage, the position, the latency) is in lane_estimates.hpp.
#pragma once

#include "qrecover/action/command_trim.hpp"
#include "qrecover/action/feed_forward.hpp"
#include "qrecover/error.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/geometry/arc.hpp"
#include "qrecover/geometry/combined_angle.hpp"
#include "qrecover/geometry/pose.hpp"
#include "qrecover/robot/command_latency.hpp"
#include "qrecover/robot/lane_estimates.hpp"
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
  /// 1 / (n + 1) toward `damage_uncertainty_rad_s`, what turn noise leaves.
  double damage_uncertainty_rad_s = deg_to_rad(2.0);
  double unknown_damage_rad_s = deg_to_rad(30.0);
  /// And the damage may change with the turn rate: by up to this share of each rad/s a predicted
  /// command turns more or less than the ones it was measured at, either way. A motor weaker than
  /// its twin takes a share of every turn (0.9 of its twin: 5 %), so a damage measured on an arc
  /// is off in a hard recovery turn against it. 4 %, with damage_error_sigmas 1.75, kept every
  /// route and line within the 10 cm lane and the default lane's forgetting within 1.5 % on the
  /// realistic Magni (docs/lane.md, "Run 713": the pairs measured, 0-5 % and 1.75-2).
  double turn_share_uncertainty = 0.04;
  /// On top: this many standard errors of the estimate, from how its samples scatter (turn
  /// noise, and the damage's share of the turn rates they were taken at); 0 on a robot without
  /// noise.
  double damage_error_sigmas = 1.75;
  /// The weight of each reported position against where the previous estimate and the period's
  /// motion put the robot, in (0, 1]; 1: the reported pose as it is. A prediction that starts
  /// from a noisy position lets through what takes the true robot beyond the lane by the noise.
  double position_gain = 0.2;
  /// A report this far from where the estimate and the motion put the robot restarts the
  /// estimate there (m): the robot did not move as the model says (held back, slipping, its
  /// speed cut by something else).
  double position_reset_m = 0.03;
  /// While training, a refused action is learnt as a step that leaves the lane (ending the
  /// episode there): its value falls and its count rises, so an explorer that tries every action
  /// moves on instead of asking for it again, and the greedy policy does not pick it.
  bool learn_refusals = true;

  bool enabled() const noexcept { return half_width_m > 0.0; }
  /// The largest the damage is thought to be before anything is measured: never below what
  /// remains known after (rad/s).
  double largest_damage_rad_s() const noexcept {
    return std::max(unknown_damage_rad_s, damage_uncertainty_rad_s);
  }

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
    require_parameter(std::isfinite(turn_share_uncertainty) && turn_share_uncertainty >= 0.0 &&
                          turn_share_uncertainty <= 1.0,
                      "LaneParams.turn_share_uncertainty", turn_share_uncertainty,
                      "must be in [0, 1]");
    require_parameter(std::isfinite(damage_error_sigmas) && damage_error_sigmas >= 0.0,
                      "LaneParams.damage_error_sigmas", damage_error_sigmas, "must be >= 0");
    require_parameter(std::isfinite(position_gain) && position_gain > 0.0 && position_gain <= 1.0,
                      "LaneParams.position_gain", position_gain, "must be in (0, 1]");
    require_parameter(std::isfinite(position_reset_m) && position_reset_m > 0.0,
                      "LaneParams.position_reset_m", position_reset_m, "must be > 0");
  }
};

/// What the shield let through.
struct ShieldDecision {
  std::size_t action = 0;
  bool overridden = false;  ///< the chosen action would have left the lane
};

/// The shield. The trainer tells it the commands of every period (advance) and the pose it ended
/// at (observe), and asks before every command (check).
class LaneShield {
public:
  /// The recovery the prediction assumes: turn rate per radian of combined angle (1/s).
  static constexpr double recovery_gain = 2.5;
  /// The recovery has turned the robot back once it came nearer the path this many periods in a
  /// row and heads along the path within settled_heading_rad: a robot still crossing toward the
  /// path at an angle may yet overshoot it.
  static constexpr std::size_t settled_periods = 2;
  static constexpr double settled_heading_rad = deg_to_rad(2.0);

  LaneShield() = default;
  /// `told`: the base as the trainer models it (its latency is the first candidate, LatencyFit).
  LaneShield(const LaneParams& params, const CombinedAngle& angle, const NominalBase& told,
             std::size_t max_latency_periods)
      : params_(params),
        angle_(angle),
        fit_(told, max_latency_periods, params.largest_damage_rad_s()) {
    params_.validate();
  }

  bool enabled() const noexcept { return params_.enabled(); }
  const LaneParams& params() const noexcept { return params_; }
  const TurnDamageEstimate& damage() const noexcept { return fit_.damage(); }
  const PositionEstimate& position() const noexcept { return position_; }
  const LatencyFit& latency() const noexcept { return fit_; }

  /// A control period has passed with the commands `sent` (newest first).
  template <std::size_t Capacity>
  void advance(const CommandHistory<Capacity>& sent) noexcept {
    fit_.advance(sent);
  }
  /// The period ended at `pose`.
  void observe(const Pose2D& pose) noexcept {
    position_.observe(pose, fit_.motion().distance_m, params_.position_gain,
                      params_.position_reset_m);
    fit_.observe(pose.yaw);
  }
  /// No pose came: the next one starts a new series.
  void break_series() noexcept {
    fit_.break_series();
    position_.restart();
  }
  /// Another run on the same robot, the base at rest: forgets the latency it fitted and the
  /// position, and keeps the damage measured so far as a young estimate (recall), as the table's
  /// file keeps it.
  void begin_run() noexcept {
    const std::optional<MeasuredDamage> damage = fit_.damage().measured();
    fit_.forget();
    position_ = {};
    if (damage) {
      fit_.recall(*damage);
    }
  }
  /// Starts from the damage an earlier run on this robot measured (saved with its table:
  /// io::save_learner) instead of from nothing.
  void recall(const MeasuredDamage& earlier) noexcept { fit_.recall(earlier); }
  /// An episode starts at `pose`, the base at rest.
  void start(const Pose2D& pose) noexcept {
    fit_.restart(pose.yaw);
    position_.restart();
    position_.observe(pose, 0.0, params_.position_gain);
  }

  /// `chosen` if the robot observed `at` (its pose, the last observed or started at, then at
  /// its estimated position; the commands in flight `sent`) can send it and still recover
  /// within the lane; else the allowed action whose turn rate is closest to it; when none is
  /// allowed, the one predicted to stay nearest the path. The command decided carries the
  /// feed-forward of `at` (with_feed_forward, the trainer's prediction's curvature): at an
  /// arc's end the curvature at the lane's own start pose may be the other piece's.
  template <class Actions, class PathT, std::size_t Capacity>
  ShieldDecision check(const Observation& at, const PathT& path,
                       const CommandHistory<Capacity>& sent, const Actions& actions,
                       const CommandTrim& trim, std::size_t chosen) const {
    const NominalBase& base = fit_.base();
    const double allowed = params_.half_width_m - params_.margin_m;
    const Start start{in_flight(position_.of(at.pose), base, sent), at.feed_forward_curvature};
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
  /// Where the next command starts to act and the velocity the base has reached then.
  struct InFlight {
    Pose2D pose;
    VelocityCommand velocity;
  };
  /// The turn-rate damage a prediction assumes: `rate` (rad/s) at the turn rate `measured_at`,
  /// and `per_turn` of each rad/s a turn rate lies above it on top (a line in the turn rate).
  struct AssumedDamage {
    double rate = 0.0;
    double measured_at = 0.0;
    double per_turn = 0.0;
    double at(double turn_rad_s) const noexcept {
      return rate + per_turn * (turn_rad_s - measured_at);
    }
  };
  AssumedDamage as_measured() const noexcept { return {damage().rate_rad_s(), 0.0, 0.0}; }

  /// That, and the curvature the next command is fed forward with.
  struct Start {
    InFlight at;
    double feed_forward_curvature = 0.0;
  };

  template <class Actions>
  static double turn_gap(const Actions& actions, std::size_t a, std::size_t b) noexcept {
    return std::fabs(actions[a].angular - actions[b].angular);
  }

  /// Holds the command `to` for `dt` s from the commanded velocity `from`, under the base's
  /// limits, moving `pose`: the base ramps what it is told, and the damage turns the robot on
  /// top. Coarser pieces than the trainer's prediction: a bound followed for seconds.
  static VelocityCommand drive(const NominalBase& base, const VelocityCommand& from,
                               const VelocityCommand& to, double dt, const AssumedDamage& damage,
                               Pose2D& pose) {
    const auto move = [&pose, &damage](double v, double w, double h) noexcept {
      integrate_arc(pose, v, w + damage.at(w), h);
    };
    return drive_ramped(from, to, base.limits(), dt, 0.25 * base.period_s(), move);
  }

  template <std::size_t Capacity>
  InFlight in_flight(Pose2D pose, const NominalBase& base,
                     const CommandHistory<Capacity>& sent) const noexcept {
    const LatencySplit& latency = base.latency();
    VelocityCommand velocity = base.velocity();
    if (latency.fraction_s > 0.0) {
      velocity =
          drive(base, velocity, sent.ago(latency.periods), latency.fraction_s, as_measured(), pose);
    }
    for (std::size_t age = latency.periods; age-- > 0;) {
      velocity = drive(base, velocity, sent.ago(age), base.period_s(), as_measured(), pose);
    }
    return {pose, velocity};
  }

  /// How far the damage may be off now (LaneParams::damage_uncertainty_rad_s and
  /// damage_error_sigmas).
  double uncertainty() const noexcept {
    const double floor = params_.damage_uncertainty_rad_s;
    const double unknown = params_.largest_damage_rad_s();
    return floor + (unknown - floor) / static_cast<double>(damage().samples() + 1) +
           params_.damage_error_sigmas * damage().standard_error_rad_s();
  }

  /// The largest |cross-track| (m) predicted when `action` is sent from `start` and the recovery
  /// follows, at either end of the damage's uncertainty, with the damage's share of the turn rate
  /// either way (four lines in the turn rate); it stops early once that exceeds `stop_above`.
  template <class Actions, class PathT>
  double peak(const Start& start, const PathT& path, const NominalBase& base,
              const Actions& actions, const CommandTrim& trim, std::size_t action,
              double stop_above) const {
    const TurnDamageEstimate& measured = damage();
    const double spread = uncertainty();
    const double share = params_.turn_share_uncertainty;
    double reach = 0.0;
    for (const double offset : {-spread, spread}) {
      for (const double per_turn : {-share, share}) {
        const AssumedDamage assumed{measured.rate_rad_s() + offset, measured.turn_rad_s(),
                                    per_turn};
        reach =
            std::max(reach, peak_at(assumed, start, path, base, actions, trim, action, stop_above));
        if (reach > stop_above || share == 0.0) {
          break;  // past the lane already, or the other share is the same line
        }
      }
      if (reach > stop_above || spread == 0.0) {
        break;
      }
    }
    return reach;
  }

  template <class Actions, class PathT>
  double peak_at(const AssumedDamage& damage, const Start& start, const PathT& path,
                 const NominalBase& base, const Actions& actions, const CommandTrim& trim,
                 std::size_t action, double stop_above) const {
    const auto periods = static_cast<std::size_t>(std::ceil(params_.horizon_s / base.period_s()));
    double reach = 0.0;
    double last = 0.0;
    std::size_t closing = 0;  // periods in a row the robot came nearer the path
    std::size_t next = action;
    double owed = 0.0;  // the turn rate the recovery's actions fell short of so far (rad/s)
    // The trainer's commands carry the path's feed-forward (with_feed_forward): so do these,
    // the recovery's with the path's curvature over the period each acts from where the robot
    // is predicted (feed_forward_curvature).
    InFlight robot = start.at;
    double curvature = start.feed_forward_curvature;
    for (std::size_t period = 0; period <= periods; ++period) {
      robot.velocity =
          drive(base, robot.velocity, with_feed_forward(trim.apply(actions[next]), curvature),
                base.period_s(), damage, robot.pose);
      const PathError error = path.project(robot.pose);
      const double off = std::fabs(error.cross_track);
      reach = std::max(reach, off);
      closing = off < last ? closing + 1 : 0;
      // Past the peak: the recovery has turned the robot back.
      if (reach > stop_above ||
          (closing >= settled_periods && std::fabs(error.heading_error) <= settled_heading_rad)) {
        break;
      }
      last = off;
      curvature = feed_forward_curvature(path, robot.pose, error,
                                         std::fabs(robot.velocity.linear) * base.period_s());
      next = recovery(error, actions, trim, damage.rate, owed);
    }
    return reach;
  }

  /// The action the assumed recovery sends at `error`: the one whose turn, with the damage,
  /// comes closest to turning toward the path's lookahead point at recovery_gain, what earlier
  /// periods fell short of (`owed`) included. The actions are a few turn rates apart: a damage
  /// between two of them, recovered with the nearest alone, leaves the robot turning short by up
  /// to half the gap for as long as that stays nearest, drifting out while the combined angle
  /// grows to the gap (at 25 deg/s apart, 5 deg: 4 cm). Mixing the two, as a table does, turns
  /// at the rate wanted on average.
  template <class Actions>
  std::size_t recovery(const PathError& error, const Actions& actions, const CommandTrim& trim,
                       double damage, double& owed) const noexcept {
    const double wanted = recovery_gain * angle_(error) - damage + owed;
    std::size_t best = 0;
    double lowest = trim.apply(actions[0]).angular;
    double highest = lowest;
    for (std::size_t a = 1; a < actions.size(); ++a) {
      const double turn = trim.apply(actions[a]).angular;
      lowest = std::min(lowest, turn);
      highest = std::max(highest, turn);
      if (std::fabs(turn - wanted) < std::fabs(trim.apply(actions[best]).angular - wanted)) {
        best = a;
      }
    }
    // Beyond the actions' range nothing more can be turned: no debt to carry.
    owed = std::clamp(wanted, lowest, highest) - trim.apply(actions[best]).angular;
    return best;
  }

  LaneParams params_{};
  CombinedAngle angle_{};
  LatencyFit fit_{};
  PositionEstimate position_{};
};

}  // namespace qrecover
