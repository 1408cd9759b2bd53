// Rewards: what a transition was worth. Any callable `double(const RewardInput&)` is a reward
// (the concept qrecover::Reward).
#pragma once

#include "qrecover/error.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/learning/reward_input.hpp"

#include <cmath>
#include <cstddef>

namespace qrecover {

/// The seed's reward -|centre - new_bin| with centre (bins - 1) / 2 (4.5 for 10 bins): best
/// when the combined angle lands in the two middle bins.
struct CentredBinReward {
  double operator()(const RewardInput& in) const noexcept {
    const double centre = 0.5 * static_cast<double>(in.angle_bin_count - 1);
    return -std::fabs(centre - static_cast<double>(in.next_state.angle_bin));
  }
};

/// A continuous reward -|combined angle| / scale (scale in rad; default 5 deg, one seed bin).
/// It breaks the tie between the two middle bins that makes the seed's tables "forget".
struct CombinedAngleReward {
  double scale_rad = deg_to_rad(5.0);

  void validate() const {
    require_parameter(std::isfinite(scale_rad) && scale_rad > 0.0, "CombinedAngleReward.scale_rad",
                      scale_rad, "must be > 0");
  }
  double operator()(const RewardInput& in) const noexcept {
    return -std::fabs(in.next.combined_angle) / scale_rad;
  }
};

}  // namespace qrecover
