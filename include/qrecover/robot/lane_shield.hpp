// A lane the robot keeps while it learns: a shield between the learner and the robot (safe RL
// by shielding, Alshiekh et al., AAAI 2018). Before a command is sent, the shield predicts where
// it takes the robot: through the commands still in flight, then the command for one period,
// then a recovery back toward the path, with the trainer's nominal model of the base (at the
// latency that explains the yaw best: LatencyFit) plus the turn-rate damage measured so far (and
// how far it may be off, at the turn rates measured and at others), from the reported position
// smoothed against its noise. A command after which even that recovery would leave the lane is
// replaced by the allowed action closest to it; the learner learns from what was sent, and is
// told the refused action as one that leaves the lane (the paper's punishment).
#pragma once

#include "qrecover/action/command_trim.hpp"
#include "qrecover/action/feed_forward.hpp"
#include "qrecover/error.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/geometry/arc.hpp"
#include "qrecover/geometry/combined_angle.hpp"
#include "qrecover/geometry/pose.hpp"
#include "qrecover/robot/command_latency.hpp"
#include "qrecover/state/observation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>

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
  /// realistic Magni (docs/results.md, "Run 713": the pairs measured, 0-5 % and 1.75-2).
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

/// The turn rate the robot adds to every command, measured: each period's observed yaw change
/// against the nominal turn of the commands that acted in it. The plain mean of the first
/// samples (an estimate within a second), then a moving average that follows a change.
class TurnDamageEstimate {
public:
  static constexpr std::size_t averaged_samples = 5;
  static constexpr std::size_t spread_samples = 50;

  /// A period ended at `yaw` (rad); its commands turned the robot `nominal_turn_rad` and, unless
  /// it stood still (no sample then: a base at rest does not show its damage), moved it.
  void observe(double yaw, double nominal_turn_rad, double period_s, bool moved) noexcept {
    if (has_yaw_ && moved) {
      const double sample = (wrap_angle(yaw - last_yaw_) - nominal_turn_rad) / period_s;
      samples_ += samples_ < max_counted ? 1 : 0;
      const std::size_t weight = std::min(samples_, averaged_samples);
      if (samples_ > 1) {
        const double deviation = sample - rate_rad_s_;
        const std::size_t spread_weight = std::min(samples_ - 1, spread_samples);
        spread_sq_ += (deviation * deviation - spread_sq_) / static_cast<double>(spread_weight);
      }
      rate_rad_s_ += (sample - rate_rad_s_) / static_cast<double>(weight);
      turn_rad_s_ += (nominal_turn_rad / period_s - turn_rad_s_) / static_cast<double>(weight);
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
  /// The nominal turn rate the samples in rate_rad_s() were taken at (rad/s, the same average).
  double turn_rad_s() const noexcept { return turn_rad_s_; }
  /// How far the samples scatter about the estimate (rad/s, RMS over the last ~spread_samples).
  double spread_rad_s() const noexcept { return std::sqrt(spread_sq_); }
  /// The estimate's own error from that scatter: the deviation of a mean of the samples it
  /// averages (the first few, then averaged_samples).
  double standard_error_rad_s() const noexcept {
    return spread_rad_s() /
           std::sqrt(static_cast<double>(std::clamp<std::size_t>(samples_, 1, averaged_samples)));
  }
  /// Samples taken (counted up to a million).
  std::size_t samples() const noexcept { return samples_; }

private:
  static constexpr std::size_t max_counted = 1000000;
  double rate_rad_s_ = 0.0;
  double turn_rad_s_ = 0.0;
  double spread_sq_ = 0.0;
  double last_yaw_ = 0.0;
  std::size_t samples_ = 0;
  bool has_yaw_ = false;
};

/// The robot's position with the reported pose's noise smoothed (a first-order filter whose
/// prediction is the period's motion along the reported yaw): white noise of deviation s on the
/// reported x and y leaves s * sqrt(gain / (2 - gain)) on the estimate. The yaw is the reported
/// one: the turn-rate damage is measured on it.
class PositionEstimate {
public:
  /// A period ended at `pose` after the robot drove `distance_m`; a report farther than
  /// `reset_m` from the prediction starts the estimate again at it.
  void observe(const Pose2D& pose, double distance_m, double gain,
               double reset_m = std::numeric_limits<double>::infinity()) noexcept {
    if (!estimate_) {
      estimate_ = pose;
      return;
    }
    Pose2D& e = *estimate_;
    const double heading = e.yaw + 0.5 * wrap_angle(pose.yaw - e.yaw);
    const double x = e.x + distance_m * std::cos(heading);
    const double y = e.y + distance_m * std::sin(heading);
    if (std::hypot(pose.x - x, pose.y - y) > reset_m) {
      ++resets_;
      e = pose;
      return;
    }
    e = {x + gain * (pose.x - x), y + gain * (pose.y - y), pose.yaw};
  }
  /// Reports that restarted the estimate.
  std::size_t resets() const noexcept { return resets_; }
  /// The next pose starts a new estimate (a gap in the poses, or the robot moved unseen).
  void restart() noexcept { estimate_.reset(); }
  /// The estimate, or `reported` when the series has none yet.
  Pose2D of(const Pose2D& reported) const noexcept { return estimate_ ? *estimate_ : reported; }

private:
  std::optional<Pose2D> estimate_;
  std::size_t resets_ = 0;
};

/// The latency the lane's model assumes, fitted online. A latency told wrong by a period makes
/// each damage sample take one command's turn for another's: the samples swing by every change
/// of command, the uncertainty they leave outgrows what any action can steer against, and the
/// shield, finding nothing safe, sends what merely stays nearest (issue 20: meters off a 5 cm
/// lane). So candidates around the told latency (half a period and a period either side, within
/// what the commands kept cover) each measure the damage through their own model of the base; the
/// lane uses the told one until another's samples scatter clearly less (switch_ratio).
class LatencyFit {
public:
  static constexpr std::size_t max_candidates = 5;
  /// The candidates, in periods from the told latency; the told one first.
  static constexpr std::array<double, max_candidates> offsets_periods{0.0, -0.5, 0.5, -1.0, 1.0};
  /// A candidate competes once it has this many samples; with two, when the samples of the one
  /// in use scatter more than the damage itself may be (its model is plainly wrong).
  static constexpr std::size_t min_samples = 5;
  static constexpr std::size_t min_samples_misfit = 2;
  /// It replaces the one in use when its spread is below this fraction of that one's: a wrong
  /// latency adds the command changes to the noise, a right one leaves the noise alone.
  static constexpr double switch_ratio = 0.5;

  LatencyFit() = default;
  /// Around `told`'s latency; `max_periods`: the longest latency (whole periods) the commands
  /// kept can replay; `misfit_rad_s`: a scatter no damage explains (LaneParams's
  /// unknown_damage_rad_s, the largest the damage is thought to be).
  LatencyFit(const NominalBase& told, std::size_t max_periods, double misfit_rad_s)
      : misfit_rad_s_(misfit_rad_s), count_(0) {
    const double period = told.period_s();
    const double told_s = told.latency().seconds(period);
    for (const double offset : offsets_periods) {
      const double latency_s = told_s + offset * period;
      const LatencySplit split = LatencySplit::of(std::max(latency_s, 0.0), period);
      if (latency_s < -1e-9 * period || split.periods > max_periods) {
        continue;
      }
      latency_s_[count_] = std::max(latency_s, 0.0);
      bases_[count_++] = NominalBase(split, period, told.limits());
    }
  }

  /// A period has passed: every candidate's model of the base moves on with the commands sent.
  template <std::size_t Capacity>
  void advance(const CommandHistory<Capacity>& sent) noexcept {
    for (std::size_t i = 0; i < count_; ++i) {
      bases_[i].advance(sent, &motions_[i]);
    }
  }
  /// The period ended at `yaw`: every candidate takes its sample, then the best one is chosen.
  void observe(double yaw) noexcept {
    for (std::size_t i = 0; i < count_; ++i) {
      damage_[i].observe(yaw, motions_[i].turn_rad, bases_[i].period_s(),
                         motions_[i].distance_m > 0.0);
    }
    const double in_use = damage_[chosen_].spread_rad_s();
    const std::size_t needed = in_use > misfit_rad_s_ ? min_samples_misfit : min_samples;
    std::size_t best = chosen_;
    for (std::size_t i = 0; i < count_; ++i) {
      if (damage_[i].samples() >= needed &&
          damage_[i].spread_rad_s() < damage_[best].spread_rad_s()) {
        best = i;
      }
    }
    if (damage_[best].spread_rad_s() < switch_ratio * in_use) {
      chosen_ = best;
      ++switches_;
    }
  }
  void break_series() noexcept {
    for (TurnDamageEstimate& d : damage_) {
      d.break_series();
    }
  }
  /// An episode starts at `yaw`, the base at rest.
  void restart(double yaw) noexcept {
    for (std::size_t i = 0; i < count_; ++i) {
      damage_[i].restart(yaw);
      bases_[i].reset();
    }
  }
  /// Back to the told latency, nothing measured.
  void forget() noexcept {
    for (std::size_t i = 0; i < count_; ++i) {
      damage_[i] = {};
      bases_[i].reset();
    }
    chosen_ = 0;
  }

  /// The candidate in use: its model of the base, what it says the last period did, its damage.
  const NominalBase& base() const noexcept { return bases_[chosen_]; }
  const NominalBase::PeriodMotion& motion() const noexcept { return motions_[chosen_]; }
  const TurnDamageEstimate& damage() const noexcept { return damage_[chosen_]; }
  /// Its latency (s), and whether it is the told one.
  double latency_s() const noexcept { return latency_s_[chosen_]; }
  bool told() const noexcept { return chosen_ == 0; }
  double told_latency_s() const noexcept { return latency_s_[0]; }
  /// Times the candidate in use changed since construction (a log's sign of a latency told wrong).
  std::size_t switches() const noexcept { return switches_; }

private:
  std::array<NominalBase, max_candidates> bases_{};
  std::array<NominalBase::PeriodMotion, max_candidates> motions_{};
  std::array<TurnDamageEstimate, max_candidates> damage_{};
  std::array<double, max_candidates> latency_s_{};
  double misfit_rad_s_ = std::numeric_limits<double>::infinity();
  std::size_t count_ = 1;  // default-constructed: one candidate, a base with no latency
  std::size_t chosen_ = 0;
  std::size_t switches_ = 0;
};

/// Tells a log when the latency the lane uses changes (LatencyFit), once per change: a fit that
/// leaves the told latency says the robot's latency was told wrong, and the trainer's own
/// prediction and reward delay still use the told one. One wording for every program.
class LatencyFitReport {
public:
  /// After an episode: a line when the fit's latency differs from the one last reported (at
  /// first, the told one), else none.
  std::optional<std::string> after_episode(const LatencyFit& fit) {
    const double reported = reported_s_.value_or(fit.told_latency_s());
    reported_s_ = fit.latency_s();
    if (fit.latency_s() == reported) {
      return std::nullopt;
    }
    if (fit.told()) {
      return fmt::format("the lane is back on the told latency of {:.3f} s", fit.latency_s());
    }
    return fmt::format(
        "the lane fits the commands to a latency of {:.3f} s, not the {:.3f} s it was told "
        "({} {} so far)",
        fit.latency_s(), fit.told_latency_s(), fit.switches(),
        fit.switches() == 1 ? "switch" : "switches");
  }

private:
  std::optional<double> reported_s_;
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
  /// Forgets what it measured (the damage, the latency, the position): another run, perhaps
  /// another robot. The base is at rest.
  void forget() noexcept {
    fit_.forget();
    position_ = {};
  }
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
    // The trainer's commands carry the path's feed-forward (with_feed_forward): so do these,
    // the recovery's at the curvature where the robot is predicted.
    InFlight robot = start.at;
    double curvature = start.feed_forward_curvature;
    for (std::size_t period = 0; period <= periods; ++period) {
      robot.velocity =
          drive(base, robot.velocity, with_feed_forward(trim.apply(actions[next]), curvature),
                base.period_s(), damage, robot.pose);
      const PathError error = path.project(robot.pose);
      curvature = error.curvature;
      const double off = std::fabs(error.cross_track);
      reach = std::max(reach, off);
      closing = off < last ? closing + 1 : 0;
      // Past the peak: the recovery has turned the robot back.
      if (reach > stop_above ||
          (closing >= settled_periods && std::fabs(error.heading_error) <= settled_heading_rad)) {
        break;
      }
      last = off;
      next = recovery(error, actions, trim, damage.rate);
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
  LatencyFit fit_{};
  PositionEstimate position_{};
};

}  // namespace qrecover
