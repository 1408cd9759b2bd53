// The seed report's two learners with compile-time sizes: the 10 x 9 table is a fixed-size
// Eigen matrix. Their values come from presets::basic() and presets::optimized().
//
//   auto trainer = qrecover::presets::optimized_trainer(/*random_seed=*/42);
#pragma once

#include "qrecover/action/action_set.hpp"
#include "qrecover/config/learner_config.hpp"
#include "qrecover/config/presets.hpp"
#include "qrecover/config/with_trainer.hpp"
#include "qrecover/explore/explorers.hpp"
#include "qrecover/learning/learning_rate.hpp"
#include "qrecover/learning/reward.hpp"
#include "qrecover/state/edge_binner.hpp"
#include "qrecover/state/state_encoder.hpp"
#include "qrecover/training/trainer.hpp"

#include <cstdint>

namespace qrecover::presets {

using BasicTrainer = Trainer<Components<SeedActionSet, UniformRandomExplorer, EpisodeDecayRate>>;
using OptimizedTrainer = Trainer<Components<SeedActionSet, LeastVisitedExplorer, VisitCountRate>>;

inline BasicTrainer basic_trainer(std::uint64_t random_seed = 0, double speed_m_s = 0.2,
                                  const EpisodeSettings& episode = {}) {
  LearnerConfig c = basic();
  c.speed_m_s = speed_m_s;
  return BasicTrainer(trainer_params(c, episode, random_seed), seed_actions(speed_m_s),
                      UniformRandomExplorer{}, c.decay_rate);
}

inline OptimizedTrainer optimized_trainer(std::uint64_t random_seed = 0, double speed_m_s = 0.2,
                                          const EpisodeSettings& episode = {}) {
  LearnerConfig c = optimized();
  c.speed_m_s = speed_m_s;
  return OptimizedTrainer(trainer_params(c, episode, random_seed), seed_actions(speed_m_s),
                          LeastVisitedExplorer{}, c.visit_rate);
}

}  // namespace qrecover::presets
