// The named learners as trainer types a program can name, return and keep as a member: sizes
// fixed at compile time (the table is a fixed-size Eigen matrix), one Trainer type each, built
// from presets::basic(), optimized() and best() by make_trainer. with_trainer is for the tools
// that choose a learner at run time.
//
//   auto trainer = qrecover::presets::optimized_trainer(/*random_seed=*/42);
//   const auto config = qrecover::presets::best(/*latency_s=*/0.15);  // the robot's, measured
//   qrecover::presets::BestTrainer best = qrecover::presets::best_trainer(config, 42);
#pragma once

#include "qrecover/action/action_set.hpp"
#include "qrecover/config/learner_config.hpp"
#include "qrecover/config/make_trainer.hpp"
#include "qrecover/config/presets.hpp"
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
/// best(): 12 angle bins (two 2.5-degree bins either side of zero), the count bonus, 1 / (1 + n)
/// and the combined-angle reward.
using BestTrainer = Trainer<Components<SeedActionSet, CountBonusExplorer, VisitCountRate,
                                       CombinedAngleReward, AngleState<EdgeBinner<12>>>>;

namespace detail {
/// A named trainer from its preset, with the actions at `speed_m_s`.
template <class TrainerT>
TrainerT at_speed(LearnerConfig c, double speed_m_s, std::uint64_t random_seed,
                  const EpisodeSettings& episode) {
  c.speed_m_s = speed_m_s;
  return make_trainer<TrainerT>(c, random_seed, episode);
}
}  // namespace detail

inline BasicTrainer basic_trainer(std::uint64_t random_seed = 0, double speed_m_s = 0.2,
                                  const EpisodeSettings& episode = {}) {
  return detail::at_speed<BasicTrainer>(basic(), speed_m_s, random_seed, episode);
}

inline OptimizedTrainer optimized_trainer(std::uint64_t random_seed = 0, double speed_m_s = 0.2,
                                          const EpisodeSettings& episode = {}) {
  return detail::at_speed<OptimizedTrainer>(optimized(), speed_m_s, random_seed, episode);
}

/// The best learner as `config` (presets::best(latency_s), perhaps changed) describes it: the
/// config is also what io::save_learner writes. Throws InvalidParameter naming the field when
/// the config was told no latency (require_latency_told) or asks for another kind or size than
/// BestTrainer's.
inline BestTrainer best_trainer(const LearnerConfig& config, std::uint64_t random_seed = 0,
                                const EpisodeSettings& episode = {}) {
  return make_trainer<BestTrainer>(config, random_seed, episode);
}

}  // namespace qrecover::presets
