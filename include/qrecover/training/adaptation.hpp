// Re-adaptation: notice that the damage changed and re-open learning without discarding the
// table. A learnt table's TD errors (or tracking errors) settle to a level; a new damage makes
// them jump far above it. The detector compares a sliding window's mean with the lowest window
// mean seen since learning (re-)started; the re-opening scales the visit counts down, so that
// the visit-count alpha rises and count-based explorers explore again, while the values stay.
#pragma once

#include "qrecover/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace qrecover {

/// What the change detector watches.
enum class ChangeSignal {
  off,       ///< no detection
  td_error,  ///< |TD error| of every learnt step
  tracking,  ///< |cross-track| after every learnt step
};

/// The most steps a detection window may hold (its buffer is allocated once).
inline constexpr std::size_t max_change_window_steps = 100000;

struct AdaptationParams {
  ChangeSignal signal = ChangeSignal::off;
  /// Learnt steps in the sliding window whose mean is compared with the learnt level.
  std::size_t window_steps = 100;
  /// A change: the window mean exceeds `threshold` times the lowest full-window mean seen
  /// since learning started or was last re-opened (the learnt level).
  double threshold = 3.0;
  /// On a detection every visit count n becomes floor(n * keep_visits): 0 forgets how often a
  /// pair was learnt (the next update replaces its value), 1 keeps the counts and only resumes
  /// exploring (the detector alone).
  double keep_visits = 0.0;
  /// and every value moves toward the initial one, Q <- q0 + keep_values * (Q - q0): the order
  /// of a state's actions stays, but actions the old damage made bad look worth a try again
  /// (the optimism of q0); 1 keeps the values.
  double keep_values = 0.5;

  bool enabled() const noexcept { return signal != ChangeSignal::off; }

  void validate() const {
    require_parameter(window_steps >= 1 && window_steps <= max_change_window_steps,
                      "AdaptationParams.window_steps", window_steps,
                      fmt::format("must be in [1, {}]", max_change_window_steps));
    require_parameter(std::isfinite(threshold) && threshold > 1.0, "AdaptationParams.threshold",
                      threshold, "must be finite and > 1");
    require_parameter(std::isfinite(keep_visits) && keep_visits >= 0.0 && keep_visits <= 1.0,
                      "AdaptationParams.keep_visits", keep_visits, "must be in [0, 1]");
    require_parameter(std::isfinite(keep_values) && keep_values >= 0.0 && keep_values <= 1.0,
                      "AdaptationParams.keep_values", keep_values, "must be in [0, 1]");
  }
};

/// Where a detection happened: in the trainer's `training_episode`-th training episode
/// (1-based), at `step` (0-based) of it.
struct ChangeDetection {
  std::size_t training_episode = 0;
  std::size_t step = 0;
};

/// A sliding-window mean and the lowest full-window mean since the last restart. No allocation
/// after construction.
class WindowLevel {
public:
  explicit WindowLevel(std::size_t window) : values_(window, 0.0) {}

  /// Adds a sample; true when the full window's mean exceeds `threshold` times the level.
  bool add(double x, double threshold) noexcept {
    sum_ += x - values_[next_];
    values_[next_] = x;
    next_ = next_ + 1 == values_.size() ? 0 : next_ + 1;
    if (count_ < values_.size()) {
      ++count_;
    }
    if (count_ < values_.size()) {
      return false;
    }
    const double mean = sum_ / static_cast<double>(values_.size());
    if (mean > threshold * level_) {
      return true;
    }
    level_ = mean < level_ ? mean : level_;
    return false;
  }
  /// Forgets the window and the level: the next full window sets a new one.
  void restart() noexcept {
    std::fill(values_.begin(), values_.end(), 0.0);
    sum_ = 0.0;
    next_ = 0;
    count_ = 0;
    level_ = std::numeric_limits<double>::infinity();
  }
  /// The learnt level; infinite until a window has filled.
  double level() const noexcept { return level_; }

private:
  std::vector<double> values_;
  double sum_ = 0.0;
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  double level_ = std::numeric_limits<double>::infinity();
};

/// The detector and the re-opening, as the trainer uses them.
class Adaptation {
public:
  explicit Adaptation(const AdaptationParams& p)
      : params_(validated(p)), window_(p.enabled() ? p.window_steps : 1) {}

  /// One learnt step of training episode `training_episode` (1-based): true when it reveals a
  /// change (the caller then re-opens learning).
  bool observe(double td_error, double cross_track, std::size_t training_episode,
               std::size_t step) noexcept {
    if (!params_.enabled()) {
      return false;
    }
    const double x = std::fabs(params_.signal == ChangeSignal::td_error ? td_error : cross_track);
    if (!window_.add(x, params_.threshold)) {
      return false;
    }
    ++detections_;
    if (!last_ || last_->training_episode != training_episode) {
      first_in_episode_ = ChangeDetection{training_episode, step};
    }
    last_ = ChangeDetection{training_episode, step};
    return true;
  }

  /// Re-opens learning on `table` (initial values `initial_value`): visit counts scaled by
  /// keep_visits, values moved toward the initial value by keep_values, the detector restarted.
  template <class Table>
  void reopen(Table& table, double initial_value) {
    if (params_.keep_visits < 1.0 || params_.keep_values < 1.0) {
      for (std::size_t s = 0; s < table.states(); ++s) {
        for (std::size_t a = 0; a < table.actions(); ++a) {
          const auto n = static_cast<double>(table.visits(s, a));
          table.set_visits(s, a, static_cast<std::uint64_t>(std::floor(n * params_.keep_visits)));
          table.set_value(
              s, a, initial_value + params_.keep_values * (table.value(s, a) - initial_value));
        }
      }
    }
    window_.restart();
  }

  const AdaptationParams& params() const noexcept { return params_; }
  std::size_t detections() const noexcept { return detections_; }
  const std::optional<ChangeDetection>& last_detection() const noexcept { return last_; }
  /// The first detection in the training episode of the last one.
  const ChangeDetection& first_in_episode() const noexcept { return first_in_episode_; }
  double level() const noexcept { return window_.level(); }

private:
  static const AdaptationParams& validated(const AdaptationParams& p) {
    p.validate();
    return p;
  }

  AdaptationParams params_;
  WindowLevel window_;
  std::size_t detections_ = 0;
  std::optional<ChangeDetection> last_;
  ChangeDetection first_in_episode_;
};

}  // namespace qrecover
