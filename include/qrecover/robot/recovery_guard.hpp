// The seed's recovery guard: after too long in an extreme bin, steer hard back to the path.
#pragma once

#include "qrecover/error.hpp"

#include <cstddef>
#include <optional>

namespace qrecover {

struct RecoveryGuardParams {
  bool enabled = true;
  /// The guard acts on the step after this many consecutive steps in the same extreme bin.
  std::size_t max_extreme_steps = 3;

  void validate() const {}
};

/// Tracks consecutive steps in the first or last combined-angle bin. On the
/// (max_extreme_steps + 1)-th it returns the strongest turn toward the path: the first bin means
/// the path lies far to the right (turn clockwise), the last far to the left. Guarded steps are
/// not learned from.
class RecoveryGuard {
public:
  explicit RecoveryGuard(RecoveryGuardParams params = {}) : params_(params) { params_.validate(); }

  void reset() noexcept {
    count_ = 0;
    last_bin_ = none;
  }

  /// Call once per decision. Returns the action to force, or nullopt to let the explorer choose.
  template <class Actions>
  std::optional<std::size_t> check(std::size_t angle_bin, std::size_t angle_bin_count,
                                   const Actions& actions) noexcept {
    const bool extreme = angle_bin == 0 || angle_bin + 1 == angle_bin_count;
    if (!extreme) {
      reset();
      return std::nullopt;
    }
    count_ = angle_bin == last_bin_ ? count_ + 1 : 1;
    last_bin_ = angle_bin;
    if (!params_.enabled || count_ <= params_.max_extreme_steps) {
      return std::nullopt;
    }
    return angle_bin == 0 ? actions.most_clockwise() : actions.most_counter_clockwise();
  }

  std::size_t consecutive_extreme_steps() const noexcept { return count_; }
  const RecoveryGuardParams& params() const noexcept { return params_; }

private:
  static constexpr std::size_t none = static_cast<std::size_t>(-1);
  RecoveryGuardParams params_;
  std::size_t count_ = 0;
  std::size_t last_bin_ = none;
};

}  // namespace qrecover
