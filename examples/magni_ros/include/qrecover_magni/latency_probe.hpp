// The latency probe's timing and statistics, without ROS: from standstill it commands turn-rate
// steps and finds, in the odometry's own timestamps, how late the base starts to follow (its dead
// time, the learner's latency_s) and how fast it then ramps (its angular acceleration, the
// learner's angular_accel_deg_s2).
//
// The turn rate is the yaw difference of two consecutive readings over their stamps' difference:
// the mean over that interval. Each step's readings are fitted, by least squares on those interval
// means, with the model the learner uses: the baseline until the onset, then a straight ramp to
// the settled level (its level late in the step, which bias and motor ratio make differ from the
// command). The ramp may start with a jump (the fake Magni's bias acts only while the motors
// drive), so the onset is not the ramp's line extrapolated to the baseline. The acceleration is
// the commanded step over the ramp's duration (the learner ramps the command; a motor ratio
// scales the ramp's height, not its duration). A ramp holding fewer than 2 readings is too fast
// to resolve at this odometry rate: no limit measured.
//
// The jump and the onset nearly trade for each other at 10-50 Hz: a later onset with a jump up to
// where the ramp has got fits almost as well, and more so under turn noise, which acts only
// while the motors drive (the readings before the onset are exact, those after are not). Fitted
// per step, the onset came out late (+10 ms at 20 Hz and 2 deg/s). A bias jumps the same way in
// every step while the traded jumps go with each ramp, up in one step and down in the next: the
// mean jump over whole pairs of steps keeps the bias and cancels the trade, and every step is
// fitted again with that jump fixed (LatencyProbe, after each pair).
//
// The step's command time is the stamp of the reading on which it was decided: the node sends
// the command as soon as that reading arrives (qrecover_latency_probe).
#pragma once

#include <qrecover/error.hpp>
#include <qrecover/geometry/angles.hpp>
#include <qrecover/training/statistics.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace qrecover::magni {

struct LatencyProbeParams {
  std::size_t steps = 10;  ///< turn-rate steps at least, alternating in sign (the robot turns back)
  /// Past `steps`, more steps in pairs while the median dead time's 95 % interval is wider than
  /// +-target_interval_s, up to max_steps: a noisy or slow odometry gets the steps it needs.
  std::size_t max_steps = 30;
  double target_interval_s = 0.01;
  double turn_rate_rad_s = 1.0;  ///< size of each step
  /// Standing still before each step, and each step's length: a latency plus ramp up to half of
  /// either is measured (the second halves give the baseline and the settled level).
  double settle_s = 2.0;
  double hold_s = 2.0;

  /// Throws InvalidParameter naming LatencyProbeParams.<field>.
  void validate() const {
    require_parameter(steps >= 1, "LatencyProbeParams.steps", steps, "must be >= 1");
    require_parameter(max_steps >= steps, "LatencyProbeParams.max_steps", max_steps,
                      "must be >= LatencyProbeParams.steps");
    require_parameter(std::isfinite(target_interval_s) && target_interval_s > 0.0,
                      "LatencyProbeParams.target_interval_s", target_interval_s, "must be > 0");
    require_parameter(std::isfinite(turn_rate_rad_s) && turn_rate_rad_s > 0.0,
                      "LatencyProbeParams.turn_rate_rad_s", turn_rate_rad_s, "must be > 0");
    require_parameter(std::isfinite(settle_s) && settle_s > 0.0, "LatencyProbeParams.settle_s",
                      settle_s, "must be > 0");
    require_parameter(std::isfinite(hold_s) && hold_s > 0.0, "LatencyProbeParams.hold_s", hold_s,
                      "must be > 0");
  }
};

/// The odometry's mean turn rate over one interval between readings, [from_s, to_s].
struct TurnRateSample {
  double from_s;
  double to_s;
  double rate_rad_s;
};

/// One step's outcome: the dead time and the ramp, or why there is none.
struct StepResponse {
  std::optional<double> latency_s;  ///< the dead time: command to the onset of the response
  /// Seconds the ramp takes per rad/s of command (1 / angular acceleration); 0: the ramp held
  /// fewer than 2 readings, too fast to resolve (no limit measured). Set with latency_s.
  double ramp_s_per_rad_s = 0.0;
  std::size_t ramp_readings = 0;  ///< odometry readings within the ramp
  std::string problem;            ///< empty when latency_s is set
  double baseline_rad_s = 0.0;
  double settled_rad_s = 0.0;
  double jump_rad_s = 0.0;  ///< the fit's jump at the onset, above the baseline
  double end_s = 0.0;       ///< when the fitted ramp ends (stamp)

  /// The angular acceleration (rad/s^2); infinite when no limit was measured.
  double accel_rad_s2() const noexcept {
    return ramp_s_per_rad_s > 0.0 ? 1.0 / ramp_s_per_rad_s
                                  : std::numeric_limits<double>::infinity();
  }
};

/// Smallest change of the turn rate, as a fraction of the commanded step, that counts as a
/// response at all (bias and motor ratio shrink it; a stopped motor gives none).
inline constexpr double min_response_ratio = 0.25;
/// Largest |baseline| before a step, as a fraction of the step: more is not standstill.
inline constexpr double max_baseline_ratio = 0.1;
/// Fewest odometry readings within a ramp that resolve it.
inline constexpr std::size_t min_ramp_readings = 2;

/// The response model fitted to one step: `baseline` until `onset_s`, a straight ramp from
/// baseline + `jump` there to `settled` at `end_s` (end_s == onset_s: a pure step), then settled.
struct RampFit {
  double onset_s = 0.0;
  double end_s = 0.0;
  double jump = 0.0;
  double sse = std::numeric_limits<double>::infinity();  ///< sum of squared residuals
};

namespace detail {

/// The model's mean over one sample's interval is p + jump * q; returns {p, q}.
struct ModelMean {
  double p;
  double q;
};

inline ModelMean model_mean(const TurnRateSample& s, double onset, double end, double base,
                            double settled) noexcept {
  const auto overlap = [&](double lo, double hi) {
    return std::max(0.0, std::min(s.to_s, hi) - std::max(s.from_s, lo));
  };
  const double inf = std::numeric_limits<double>::infinity();
  const double span = s.to_s - s.from_s;
  const double before = overlap(-inf, onset);
  const double after = overlap(std::max(onset, end), inf);
  double ramp = 0.0;
  double w = 0.0;  // integral of the ramp's weight (1 at the onset, 0 at the end) over the overlap
  if (end > onset) {
    const double lo = std::max(s.from_s, onset);
    const double hi = std::min(s.to_s, end);
    if (hi > lo) {
      ramp = hi - lo;
      w = ((end - lo) * (end - lo) - (end - hi) * (end - hi)) / (2.0 * (end - onset));
    }
  }
  // On the ramp the level is settled + (base + jump - settled) * weight.
  const double p = (base * before + settled * (ramp + after) + (base - settled) * w) / span;
  return {p, w / span};
}

/// The best jump for one (onset, end) and its residual, in closed form (the model is linear in
/// it), or `jump` when given. The ramp must rise at least `min_rise` toward the settled level: a
/// jump all the way would make any ramp flat, and every end fit a pure step.
inline RampFit fit_at(const std::vector<TurnRateSample>& samples, double onset, double end,
                      double base, double settled, double min_rise,
                      const std::optional<double>& jump) noexcept {
  double sqq = 0.0;
  double sqr = 0.0;
  for (const TurnRateSample& s : samples) {
    const ModelMean m = model_mean(s, onset, end, base, settled);
    sqq += m.q * m.q;
    sqr += m.q * (s.rate_rad_s - m.p);
  }
  RampFit f{onset, end, jump ? *jump : (sqq > 1e-12 ? sqr / sqq : 0.0), 0.0};
  const double up = settled >= base ? 1.0 : -1.0;
  f.jump = up * std::min(up * f.jump, std::fabs(settled - base) - min_rise);
  for (const TurnRateSample& s : samples) {
    const ModelMean m = model_mean(s, onset, end, base, settled);
    const double r = s.rate_rad_s - m.p - f.jump * m.q;
    f.sse += r * r;
  }
  return f;
}

/// The best fit on a grid of `step` over onset in [lo_onset, hi_onset], end in [lo_end, hi_end]
/// and onset <= end <= onset + max_ramp.
inline RampFit grid_fit(const std::vector<TurnRateSample>& samples, double lo_onset,
                        double hi_onset, double lo_end, double hi_end, double max_ramp, double step,
                        double base, double settled, double min_rise,
                        const std::optional<double>& jump) noexcept {
  RampFit best;
  for (double onset = lo_onset; onset <= hi_onset + 1e-12; onset += step) {
    const double last_end = std::min(hi_end, onset + max_ramp);
    for (double end = std::max(onset, lo_end); end <= last_end + 1e-12; end += step) {
      const RampFit f = fit_at(samples, onset, end, base, settled, min_rise, jump);
      if (f.sse < best.sse) {
        best = f;
      }
    }
  }
  return best;
}

}  // namespace detail

/// The coarse grid's step: a quarter of the median odometry interval, at most 5 ms, and never
/// below 1 ms, so one pair of readings stamped close together cannot make the grid (and the time
/// in the odometry callback) explode. Coarser, at 20 Hz odometry, the refinement around the
/// coarse best missed the true onset of a step whose bias jumps against the ramp (+23 ms).
inline double coarse_grid_step(const std::vector<TurnRateSample>& samples, double span_s) {
  std::vector<double> intervals;
  intervals.reserve(samples.size());
  for (const TurnRateSample& s : samples) {
    intervals.push_back(s.to_s - s.from_s);
  }
  double typical = span_s;
  if (!intervals.empty()) {
    const auto middle = intervals.begin() + static_cast<std::ptrdiff_t>(intervals.size() / 2);
    std::nth_element(intervals.begin(), middle, intervals.end());
    typical = std::min(typical, *middle);
  }
  return std::max(std::min(0.25 * typical, 0.005), 1e-3);
}

/// Where fit_ramp looks for the onset and the end, within [from_s, to_s].
struct FitWindow {
  double from_s;
  double to_s;
  double lo_onset_s;
  double hi_onset_s;
  double lo_end_s;
  double hi_end_s;
};

/// Fits the response model to `samples` (all after the command, before `to_s`), with ramps up to
/// `max_ramp` s (0: a pure step) and the jump fitted, or `jump`: a coarse grid
/// (coarse_grid_step) over the window, refined around its best.
inline RampFit fit_ramp(const std::vector<TurnRateSample>& samples, const FitWindow& w,
                        double max_ramp, double base, double settled, double min_rise,
                        const std::optional<double>& jump = std::nullopt) {
  const double coarse = coarse_grid_step(samples, w.to_s - w.from_s);
  const RampFit c = detail::grid_fit(samples, w.lo_onset_s, w.hi_onset_s, w.lo_end_s, w.hi_end_s,
                                     max_ramp, coarse, base, settled, min_rise, jump);
  const double fine = coarse / 20.0;
  return detail::grid_fit(samples, std::max(w.from_s, c.onset_s - coarse),
                          std::min(w.to_s, c.onset_s + coarse),
                          std::max(w.from_s, c.end_s - coarse), std::min(w.to_s, c.end_s + coarse),
                          max_ramp, fine, base, settled, min_rise, jump);
}

/// A step fitted again with a given jump: the onset and end are sought within reach_s of the
/// step's own fit (the trade moves them by less), not over the whole step, since every step is
/// fitted again after every pair.
struct JumpRefit {
  double jump_rad_s;
  double onset_s;
  double end_s;
  static constexpr double reach_s = 0.05;
};

/// The dead time and ramp of a step of `commanded_rad_s` sent at `command_s`, with the jump
/// fitted, or as `refit` gives it; `samples` cover the settle window before it and the hold
/// window after it, in time order.
inline StepResponse analyse_step(const std::vector<TurnRateSample>& samples, double command_s,
                                 double commanded_rad_s, const LatencyProbeParams& p,
                                 const std::optional<JumpRefit>& refit = std::nullopt) {
  StepResponse r;
  std::vector<double> before;
  std::vector<double> late;
  std::vector<TurnRateSample> response;
  // The second half of each window: the previous step may still act early in the settle window
  // (latency), and this one early in the hold window.
  const double still_from = command_s - 0.5 * p.settle_s;
  const double late_from = command_s + 0.5 * p.hold_s;
  for (const TurnRateSample& s : samples) {
    if (s.to_s <= command_s) {
      if (s.from_s >= still_from) {
        before.push_back(s.rate_rad_s);
      }
    } else if (s.from_s >= late_from) {
      late.push_back(s.rate_rad_s);
    } else if (s.from_s >= command_s) {
      response.push_back(s);
    }
  }
  if (before.size() < 3 || late.size() < 3) {
    r.problem = fmt::format("too few odometry readings ({} before the step, {} late in it)",
                            before.size(), late.size());
    return r;
  }
  r.baseline_rad_s = stats::median(before);
  r.settled_rad_s = stats::median(late);
  const double step = std::fabs(commanded_rad_s);
  if (std::fabs(r.baseline_rad_s) > max_baseline_ratio * step) {
    r.problem =
        fmt::format("not at standstill before the step (turn rate {:.3f} rad/s)", r.baseline_rad_s);
    return r;
  }
  const double change = r.settled_rad_s - r.baseline_rad_s;
  if (change * commanded_rad_s < min_response_ratio * step * step) {
    r.problem = fmt::format(
        "the turn rate did not follow the {:+.3f} rad/s step (it went from {:.3f} to {:.3f} "
        "rad/s): motors off, e-stop pressed, or the wrong ~cmd_vel_topic?",
        commanded_rad_s, r.baseline_rad_s, r.settled_rad_s);
    return r;
  }
  const double fit_to = response.empty() ? late_from : response.back().to_s;
  const auto fit = [&](double max_ramp) {
    FitWindow w{command_s, fit_to, command_s, fit_to, command_s, fit_to};
    std::optional<double> jump;
    if (refit) {
      jump = refit->jump_rad_s;
      w.lo_onset_s = std::max(command_s, refit->onset_s - JumpRefit::reach_s);
      w.hi_onset_s = std::min(fit_to, refit->onset_s + JumpRefit::reach_s);
      w.lo_end_s = std::max(command_s, refit->end_s - JumpRefit::reach_s);
      w.hi_end_s = std::min(fit_to, refit->end_s + JumpRefit::reach_s);
    }
    return fit_ramp(response, w, max_ramp, r.baseline_rad_s, r.settled_rad_s,
                    min_response_ratio * step, jump);
  };
  RampFit f = fit(fit_to - command_s);
  // A response still ramping at the end of the fitted window is not measured.
  const double last_span = response.empty() ? 0.0 : response.back().to_s - response.back().from_s;
  if (response.empty() || f.end_s > fit_to - last_span) {
    r.problem = fmt::format(
        "the turn rate had not settled {:.2f} s into the step: raise hold_s and settle_s "
        "(a latency plus ramp up to half of each is measured)",
        0.5 * p.hold_s);
    return r;
  }
  for (const TurnRateSample& s : response) {
    r.ramp_readings += s.to_s > f.onset_s && s.to_s < f.end_s ? 1 : 0;
  }
  if (r.ramp_readings >= min_ramp_readings) {
    r.ramp_s_per_rad_s = (f.end_s - f.onset_s) / step;
  } else {
    f = fit(0.0);  // within one reading the ramp is not resolved: its onset would not be either
  }
  r.latency_s = f.onset_s - command_s;
  r.jump_rad_s = f.jump;
  r.end_s = f.end_s;
  return r;
}

/// Median, quartiles and range of one measured quantity over the steps.
struct Spread {
  double median = 0.0;
  double q25 = 0.0;
  double q75 = 0.0;
  double min = 0.0;
  double max = 0.0;
};

inline Spread spread_of(const std::vector<double>& values) {
  if (values.empty()) {
    return {};
  }
  return {stats::median(values), stats::quantile(values, 0.25), stats::quantile(values, 0.75),
          stats::quantile(values, 0.0), stats::quantile(values, 1.0)};
}

/// A distribution-free 95 % interval of the median: the order statistics of ranks
/// n/2 -+ 0.98 sqrt(n) (the binomial's normal approximation), clamped to the sample.
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  double half_width() const noexcept { return 0.5 * (hi - lo); }
};

inline Interval median_interval(std::vector<double> values) {
  if (values.empty()) {
    return {};
  }
  std::sort(values.begin(), values.end());
  const double n = static_cast<double>(values.size());
  const double reach = 0.98 * std::sqrt(n);
  const auto rank = [&](double r) {  // 1-based rank, clamped, to an index
    return static_cast<std::size_t>(std::clamp(r, 1.0, n)) - 1;
  };
  return {values[rank(std::floor(0.5 * n - reach))], values[rank(std::ceil(0.5 * n + reach))]};
}

/// The steps' dead times and ramps.
struct LatencyReport {
  std::size_t steps = 0;     ///< steps run
  std::size_t measured = 0;  ///< steps that gave a latency (and a ramp)
  Spread latency_s;
  Interval latency_interval_s;  ///< of the median dead time (the confidence printed)
  /// Seconds of ramp per rad/s of step (1 / acceleration): 0 for a step too fast to resolve, so
  /// the median says whether most steps measured a limit.
  Spread ramp_s_per_rad_s;
  std::size_t limited = 0;  ///< steps whose ramp was resolved

  /// The learner's ~latency_s: the median, at least 0, to the millisecond.
  double recommended_latency_s() const noexcept {
    return std::max(0.0, std::round(latency_s.median * 1e3) / 1e3);
  }
  /// False when the median step was too fast to resolve: no limit measured.
  bool limit_measured() const noexcept { return ramp_s_per_rad_s.median > 0.0; }
  /// The learner's ~angular_accel_deg_s2: 1 / the median ramp time, to the degree; 0 (the
  /// learner's "no limit known") when no limit was measured.
  double recommended_angular_accel_deg_s2() const noexcept {
    return limit_measured() ? std::round(rad_to_deg(1.0 / ramp_s_per_rad_s.median)) : 0.0;
  }
};

inline LatencyReport latency_report(const std::vector<StepResponse>& measured, std::size_t steps) {
  LatencyReport r;
  r.steps = steps;
  r.measured = measured.size();
  std::vector<double> latencies;
  std::vector<double> ramps;
  for (const StepResponse& m : measured) {
    latencies.push_back(*m.latency_s);
    ramps.push_back(m.ramp_s_per_rad_s);
    r.limited += m.ramp_s_per_rad_s > 0.0 ? 1 : 0;
  }
  r.latency_s = spread_of(latencies);
  r.latency_interval_s = median_interval(latencies);
  r.ramp_s_per_rad_s = spread_of(ramps);
  return r;
}

/// A step as it was run and its analysis.
struct ProbeStep {
  std::vector<TurnRateSample> samples;
  double command_s = 0.0;
  double command_rad_s = 0.0;
  StepResponse free_fit;  ///< with the jump fitted
  StepResponse response;  ///< the final one: with the run's jump when there is one
};

/// The run's jump: the mean fitted jump over the complete pairs whose steps both resolved a ramp
/// (see the top of this file); nullopt without one.
inline std::optional<double> run_jump(const std::vector<ProbeStep>& steps) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 1; i < steps.size(); i += 2) {
    const StepResponse& a = steps[i - 1].free_fit;
    const StepResponse& b = steps[i].free_fit;
    if (a.latency_s && b.latency_s && a.ramp_s_per_rad_s > 0.0 && b.ramp_s_per_rad_s > 0.0) {
      sum += a.jump_rad_s + b.jump_rad_s;
      n += 2;
    }
  }
  return n == 0 ? std::nullopt : std::optional<double>(sum / static_cast<double>(n));
}

/// The step schedule, fed one odometry reading at a time: still for settle_s, a turn-rate step
/// for hold_s (alternating sign), then the next step. After each pair every step is fitted again
/// with the run's jump fixed (run_jump); a step whose ramp that fit does not resolve, or that
/// gives no latency with it, keeps its own fit.
class LatencyProbe {
public:
  explicit LatencyProbe(const LatencyProbeParams& params) : p_(validated(params)) {}

  /// Feeds one odometry reading (its stamp and yaw); returns the turn rate to command from now
  /// until the next reading. Readings whose stamp does not advance are ignored.
  double on_odometry(double stamp_s, double yaw_rad) {
    if (done()) {
      return 0.0;
    }
    if (!last_) {
      last_ = Reading{stamp_s, yaw_rad};
      phase_start_s_ = stamp_s;
      return 0.0;
    }
    if (!(stamp_s > last_->stamp_s)) {
      return command_;
    }
    samples_.push_back({last_->stamp_s, stamp_s,
                        wrap_angle(yaw_rad - last_->yaw_rad) / (stamp_s - last_->stamp_s)});
    last_ = Reading{stamp_s, yaw_rad};
    if (command_ == 0.0 && stamp_s >= phase_start_s_ + p_.settle_s) {
      command_ = (steps_.size() % 2 == 0 ? 1.0 : -1.0) * p_.turn_rate_rad_s;
      command_s_ = stamp_s;
    } else if (command_ != 0.0 && stamp_s >= command_s_ + p_.hold_s) {
      ProbeStep step;
      step.free_fit = analyse_step(samples_, command_s_, command_, p_);
      step.response = step.free_fit;
      step.samples = std::move(samples_);
      step.command_s = command_s_;
      step.command_rad_s = command_;
      steps_.push_back(std::move(step));
      samples_.clear();
      if (steps_.size() % 2 == 0) {
        refit();
      }
      // Every other step (the robot has turned back where it started): enough once the dead
      // time's interval is narrow, or when too few steps measured one to repeat them for it
      // (motors off: the problems say why).
      enough_ = steps_.size() % 2 == 0 &&
                (measured().size() < 2 ||
                 report().latency_interval_s.half_width() <= p_.target_interval_s);
      command_ = 0.0;
      phase_start_s_ = stamp_s;
    }
    return command_;
  }

  bool done() const noexcept {
    return steps_.size() >= p_.max_steps || (steps_.size() >= p_.steps && enough_);
  }
  /// Steps finished so far.
  std::size_t steps_done() const noexcept { return steps_.size(); }
  /// Every step so far, in order; the last one's response is its own fit until its pair is done.
  const std::vector<ProbeStep>& steps() const noexcept { return steps_; }
  /// The jump every step was fitted with last (nullopt: none yet, each step its own).
  const std::optional<double>& jump_rad_s() const noexcept { return jump_; }
  /// The steps that gave a latency.
  std::vector<StepResponse> measured() const {
    std::vector<StepResponse> out;
    for (const ProbeStep& s : steps_) {
      if (s.response.latency_s) {
        out.push_back(s.response);
      }
    }
    return out;
  }
  /// "step N: why" for each step that gave no latency.
  std::vector<std::string> problems() const {
    std::vector<std::string> out;
    for (std::size_t i = 0; i < steps_.size(); ++i) {
      if (!steps_[i].response.latency_s) {
        out.push_back(fmt::format("step {}: {}", i + 1, steps_[i].response.problem));
      }
    }
    return out;
  }
  LatencyReport report() const { return latency_report(measured(), steps_.size()); }
  const LatencyProbeParams& params() const noexcept { return p_; }

private:
  static const LatencyProbeParams& validated(const LatencyProbeParams& p) {
    p.validate();
    return p;
  }

  void refit() {
    jump_ = run_jump(steps_);
    if (!jump_) {
      return;
    }
    for (ProbeStep& s : steps_) {
      if (!s.free_fit.latency_s || s.free_fit.ramp_s_per_rad_s <= 0.0) {
        continue;  // without a resolved ramp the jump does not enter the fit
      }
      const JumpRefit near{*jump_, s.command_s + *s.free_fit.latency_s, s.free_fit.end_s};
      StepResponse fixed = analyse_step(s.samples, s.command_s, s.command_rad_s, p_, near);
      s.response = fixed.latency_s && fixed.ramp_s_per_rad_s > 0.0 ? fixed : s.free_fit;
    }
  }

  struct Reading {
    double stamp_s;
    double yaw_rad;
  };

  LatencyProbeParams p_;
  std::optional<Reading> last_;
  std::vector<TurnRateSample> samples_;
  std::vector<ProbeStep> steps_;
  std::optional<double> jump_;
  bool enough_ = false;  ///< no more steps needed past `steps` (after an even step)
  double phase_start_s_ = 0.0;
  double command_ = 0.0;
  double command_s_ = 0.0;
};

}  // namespace qrecover::magni
