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

namespace detail {
/// A fixed-size trainer from a preset: its parameters, the seed's actions at `speed_m_s`, and
/// the preset's rate (the member `rate` of LearnerConfig).
template <class TrainerT, class Rate>
TrainerT seed_trainer(LearnerConfig c, Rate LearnerConfig::*rate, std::uint64_t random_seed,
                      double speed_m_s, const EpisodeSettings& episode) {
  c.speed_m_s = speed_m_s;
  return TrainerT(trainer_params(c, episode, random_seed), seed_actions(speed_m_s), {}, c.*rate);
}
}  // namespace detail

inline BasicTrainer basic_trainer(std::uint64_t random_seed = 0, double speed_m_s = 0.2,
                                  const EpisodeSettings& episode = {}) {
  return detail::seed_trainer<BasicTrainer>(basic(), &LearnerConfig::decay_rate, random_seed,
                                            speed_m_s, episode);
}

inline OptimizedTrainer optimized_trainer(std::uint64_t random_seed = 0, double speed_m_s = 0.2,
                                          const EpisodeSettings& episode = {}) {
  return detail::seed_trainer<OptimizedTrainer>(optimized(), &LearnerConfig::visit_rate,
                                                random_seed, speed_m_s, episode);
}

}  // namespace qrecover::presets
