// What a reward is given about a step (the concept qrecover::Reward takes it).
#pragma once

#include "qrecover/state/observation.hpp"

#include <cstddef>

namespace qrecover {

/// Everything a reward may look at, about the step just taken.
struct RewardInput {
  Observation next;         ///< observation after the step
  EncodedState next_state;  ///< its state and combined-angle bin
  std::size_t angle_bin_count = 0;
  std::size_t action = 0;  ///< the action that was taken
};

}  // namespace qrecover
