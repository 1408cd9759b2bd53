// What the lane (lane_shield.hpp) knows of the robot, measured while it drives: the turn-rate
// damage (TurnDamageEstimate), the position smoothed against the reported pose's noise
// (PositionEstimate), and the latency that explains the yaw best (LatencyFit, with the line a
// log prints when it changes: LatencyFitReport).
#pragma once

#include "qrecover/geometry/angles.hpp"
#include "qrecover/geometry/pose.hpp"
#include "qrecover/robot/command_latency.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>

namespace qrecover {

/// What a TurnDamageEstimate measured, kept with a table so that the next run's lane starts from
/// it (rad/s): the damage, the nominal turn rate it was measured at, how its samples scattered.
struct MeasuredDamage {
  double rate_rad_s = 0.0;
  double turn_rad_s = 0.0;
  double spread_rad_s = 0.0;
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
  /// Starts from what an earlier run measured, weighed as one moving average's worth of samples
  /// (averaged_samples): the first periods' samples move it at once, and the uncertainty the
  /// lane adds for a young estimate is that of one a second old, not of one measured for hours.
  /// The damage may have changed since.
  void recall(const MeasuredDamage& earlier) noexcept {
    rate_rad_s_ = earlier.rate_rad_s;
    turn_rad_s_ = earlier.turn_rad_s;
    spread_sq_ = earlier.spread_rad_s * earlier.spread_rad_s;
    samples_ = averaged_samples;
  }
  /// What it measured, once it averages a full window (averaged_samples): recall() weighs what
  /// it is given as that many samples, and fewer are not worth it.
  std::optional<MeasuredDamage> measured() const noexcept {
    if (samples_ < averaged_samples) {
      return std::nullopt;
    }
    return MeasuredDamage{rate_rad_s_, turn_rad_s_, spread_rad_s()};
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
  /// Every candidate starts from the damage an earlier run measured (TurnDamageEstimate::recall);
  /// their samples decide the latency again.
  void recall(const MeasuredDamage& earlier) noexcept {
    for (std::size_t i = 0; i < count_; ++i) {
      damage_[i].recall(earlier);
    }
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

}  // namespace qrecover
