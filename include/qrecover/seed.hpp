// The seed report's two configurations, one line each:
//   auto trainer = qrecover::seed::optimized_trainer(/*seed=*/42);
#pragma once

#include "qrecover/action/action_set.hpp"
#include "qrecover/explore/explorers.hpp"
#include "qrecover/learning/learning_rate.hpp"
#include "qrecover/learning/reward.hpp"
#include "qrecover/state/state_encoder.hpp"
#include "qrecover/training/trainer.hpp"

#include <cstdint>

namespace qrecover::seed {

/// Random actions, alpha 0.5 lowered by hand to 0.1, no discount.
using BasicTrainer = Trainer<UniformRandomExplorer, EpisodeDecayRate, CentredBinReward,
                             AngleState<SeedBinner>, SeedActionSet>;
/// Least-tried action, alpha = 1 / (1 + visits), discount 0.5.
using OptimizedTrainer = Trainer<LeastVisitedExplorer, VisitCountRate, CentredBinReward,
                                 AngleState<SeedBinner>, SeedActionSet>;

inline TrainerParams basic_params(std::uint64_t seed = 0) {
  TrainerParams p;
  p.learning.gamma = 0.0;
  p.seed = seed;
  return p;
}

inline TrainerParams optimized_params(std::uint64_t seed = 0) {
  TrainerParams p;
  p.learning.gamma = 0.5;
  p.seed = seed;
  return p;
}

inline BasicTrainer basic_trainer(std::uint64_t seed = 0, double speed_m_s = 0.2) {
  return BasicTrainer(basic_params(seed), seed_actions(speed_m_s), UniformRandomExplorer{},
                      EpisodeDecayRate{});
}

inline OptimizedTrainer optimized_trainer(std::uint64_t seed = 0, double speed_m_s = 0.2) {
  return OptimizedTrainer(optimized_params(seed), seed_actions(speed_m_s), LeastVisitedExplorer{},
                          VisitCountRate{});
}

}  // namespace qrecover::seed
