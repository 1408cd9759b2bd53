// The latency probe's timing and statistics, without ROS: from standstill it commands turn-rate
// steps and finds, in the odometry's own timestamps, when the odometry's turn rate responds.
//
// "Responds": the turn rate crosses `response_fraction` (half) of the way from its level before
// the step (the baseline) to its level late in the step (the settled level, which bias and motor
// ratio make differ from the command), and stays across for `confirm_samples` readings, so one
// noisy reading does not count. The turn rate is the yaw difference of two consecutive readings
// over their stamps' difference: the mean over that interval, placed at its middle; the crossing
// is interpolated between the two readings around it. For a pure delay this recovers the delay
// to within a small part of the odometry period, also between whole periods.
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
#include <optional>
#include <string>
#include <vector>

namespace qrecover::magni {

struct LatencyProbeParams {
  std::size_t steps = 10;        ///< turn-rate steps, alternating in sign (the robot turns back)
  double turn_rate_rad_s = 0.5;  ///< size of each step
  /// Standing still before each step, and each step's length: latencies up to half of either
  /// are measured (the second halves give the baseline and the settled level).
  double settle_s = 1.0;
  double hold_s = 1.5;
  double response_fraction = 0.5;   ///< how far from baseline to settled level counts as responded
  std::size_t confirm_samples = 3;  ///< readings in a row beyond that level

  /// Throws InvalidParameter naming LatencyProbeParams.<field>.
  void validate() const {
    require_parameter(steps >= 1, "LatencyProbeParams.steps", steps, "must be >= 1");
    require_parameter(std::isfinite(turn_rate_rad_s) && turn_rate_rad_s > 0.0,
                      "LatencyProbeParams.turn_rate_rad_s", turn_rate_rad_s, "must be > 0");
    require_parameter(std::isfinite(settle_s) && settle_s > 0.0, "LatencyProbeParams.settle_s",
                      settle_s, "must be > 0");
    require_parameter(std::isfinite(hold_s) && hold_s > 0.0, "LatencyProbeParams.hold_s", hold_s,
                      "must be > 0");
    require_parameter(
        std::isfinite(response_fraction) && response_fraction > 0.0 && response_fraction < 1.0,
        "LatencyProbeParams.response_fraction", response_fraction, "must be in (0, 1)");
    require_parameter(confirm_samples >= 1, "LatencyProbeParams.confirm_samples", confirm_samples,
                      "must be >= 1");
  }
};

/// The odometry's turn rate over one interval between readings, placed at its middle.
struct TurnRateSample {
  double t_s;
  double rate_rad_s;
};

/// One step's outcome: the latency, or why there is none.
struct StepResponse {
  std::optional<double> latency_s;
  std::string problem;  ///< empty when latency_s is set
  double baseline_rad_s = 0.0;
  double settled_rad_s = 0.0;
};

/// Smallest change of the turn rate, as a fraction of the commanded step, that counts as a
/// response at all (bias and motor ratio shrink it; a stopped motor gives none).
inline constexpr double min_response_ratio = 0.25;
/// Largest |baseline| before a step, as a fraction of the step: more is not standstill.
inline constexpr double max_baseline_ratio = 0.1;

/// When the turn rate responded to a step of `commanded_rad_s` sent at `command_s`; `samples`
/// cover the settle window before it and the hold window after it, in time order.
inline StepResponse analyse_step(const std::vector<TurnRateSample>& samples, double command_s,
                                 double commanded_rad_s, const LatencyProbeParams& p) {
  StepResponse r;
  std::vector<double> before;
  std::vector<double> late;
  // The second half of each window: the previous step may still act early in the settle window
  // (latency), and this one early in the hold window.
  const double still_from = command_s - 0.5 * p.settle_s;
  const double late_from = command_s + 0.5 * p.hold_s;
  for (const TurnRateSample& s : samples) {
    if (s.t_s <= command_s) {
      if (s.t_s >= still_from) {
        before.push_back(s.rate_rad_s);
      }
    } else if (s.t_s >= late_from) {
      late.push_back(s.rate_rad_s);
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
  const double level = r.baseline_rad_s + p.response_fraction * change;
  const auto beyond = [&](const TurnRateSample& s) { return (s.rate_rad_s - level) * change > 0; };
  std::size_t run = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (samples[i].t_s <= command_s || !beyond(samples[i])) {
      run = 0;
      continue;
    }
    if (++run < p.confirm_samples) {
      continue;
    }
    const std::size_t first = i + 1 - run;  // the first reading of the run, after the command
    const TurnRateSample& b = samples[first];
    double crossing = b.t_s;
    if (first > 0) {
      const TurnRateSample& a = samples[first - 1];
      crossing = a.t_s + (level - a.rate_rad_s) / (b.rate_rad_s - a.rate_rad_s) * (b.t_s - a.t_s);
    }
    if (crossing >= late_from) {
      break;
    }
    r.latency_s = crossing - command_s;
    return r;
  }
  r.problem = fmt::format(
      "the turn rate responded no earlier than {:.2f} s into the step: raise "
      "hold_s and settle_s (latencies up to half of each are measured)",
      0.5 * p.hold_s);
  return r;
}

/// The latencies measured: quantiles over the steps that gave one.
struct LatencyReport {
  std::size_t steps = 0;     ///< steps run
  std::size_t measured = 0;  ///< steps that gave a latency
  double median_s = 0.0;
  double q25_s = 0.0;
  double q75_s = 0.0;
  double min_s = 0.0;
  double max_s = 0.0;
  /// The learner's ~latency_s: the median, at least 0, to the millisecond.
  double recommended_latency_s() const noexcept {
    return std::max(0.0, std::round(median_s * 1e3) / 1e3);
  }
};

inline LatencyReport latency_report(const std::vector<double>& latencies, std::size_t steps) {
  LatencyReport r;
  r.steps = steps;
  r.measured = latencies.size();
  if (latencies.empty()) {
    return r;
  }
  r.median_s = stats::median(latencies);
  r.q25_s = stats::quantile(latencies, 0.25);
  r.q75_s = stats::quantile(latencies, 0.75);
  r.min_s = stats::quantile(latencies, 0.0);
  r.max_s = stats::quantile(latencies, 1.0);
  return r;
}

/// The step schedule, fed one odometry reading at a time: still for settle_s, a turn-rate step
/// for hold_s (alternating sign), analysed once it ends; then the next step.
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
    samples_.push_back({0.5 * (last_->stamp_s + stamp_s),
                        wrap_angle(yaw_rad - last_->yaw_rad) / (stamp_s - last_->stamp_s)});
    last_ = Reading{stamp_s, yaw_rad};
    if (command_ == 0.0 && stamp_s >= phase_start_s_ + p_.settle_s) {
      command_ = (step_ % 2 == 0 ? 1.0 : -1.0) * p_.turn_rate_rad_s;
      command_s_ = stamp_s;
    } else if (command_ != 0.0 && stamp_s >= command_s_ + p_.hold_s) {
      StepResponse r = analyse_step(samples_, command_s_, command_, p_);
      last_response_ = r;
      if (r.latency_s) {
        latencies_.push_back(*r.latency_s);
      } else {
        problems_.push_back(fmt::format("step {}: {}", step_ + 1, r.problem));
      }
      ++step_;
      command_ = 0.0;
      phase_start_s_ = stamp_s;
      samples_.clear();
    }
    return command_;
  }

  bool done() const noexcept { return step_ >= p_.steps; }
  /// Steps finished so far.
  std::size_t steps_done() const noexcept { return step_; }
  /// The response of the step that finished last (nullopt before the first).
  const std::optional<StepResponse>& last_response() const noexcept { return last_response_; }
  const std::vector<double>& latencies() const noexcept { return latencies_; }
  const std::vector<std::string>& problems() const noexcept { return problems_; }
  LatencyReport report() const { return latency_report(latencies_, step_); }
  const LatencyProbeParams& params() const noexcept { return p_; }

private:
  static const LatencyProbeParams& validated(const LatencyProbeParams& p) {
    p.validate();
    return p;
  }

  struct Reading {
    double stamp_s;
    double yaw_rad;
  };

  LatencyProbeParams p_;
  std::optional<Reading> last_;
  std::vector<TurnRateSample> samples_;
  std::vector<double> latencies_;
  std::vector<std::string> problems_;
  std::optional<StepResponse> last_response_;
  std::size_t step_ = 0;
  double phase_start_s_ = 0.0;
  double command_ = 0.0;
  double command_s_ = 0.0;
};

}  // namespace qrecover::magni
