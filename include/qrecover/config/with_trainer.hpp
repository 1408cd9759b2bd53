// Calls a generic callable with the concrete Trainer<...> a LearnerConfig names, for the tools
// that choose a learner at run time (qrecover-sim, the ROS node). A program that knows its
// learner names its type instead (seed_trainers.hpp: presets::BestTrainer, ...).
//
// The explorer and rate kinds are run-time choices, but each combination is its own Trainer
// type: the dispatch happens once, before the first episode, so the step path is fully
// templated (no virtual calls). Sizes are run-time (Dynamic) because bins and actions
// come from flags. Every combination is instantiated: 15 trainer types, and their compile time.
#pragma once

#include "qrecover/config/learner_config.hpp"
#include "qrecover/config/make_trainer.hpp"
#include "qrecover/explore/explorers.hpp"
#include "qrecover/learning/learning_rate.hpp"
#include "qrecover/training/trainer.hpp"

#include <utility>

namespace qrecover {

namespace factory_detail {

template <class Explorer, class Rate, class F>
decltype(auto) make_and_call(const LearnerConfig& c, const TrainerParams& p, F&& f) {
  auto trainer = make_trainer<ConfigTrainer<Explorer, Rate>>(c, p);
  return std::forward<F>(f)(trainer);
}

template <class Explorer, class F>
decltype(auto) pick_rate(const LearnerConfig& c, const TrainerParams& p, F&& f) {
  switch (c.rate) {
    case RateKind::constant:
      return make_and_call<Explorer, ConstantRate>(c, p, std::forward<F>(f));
    case RateKind::episode_decay:
      return make_and_call<Explorer, EpisodeDecayRate>(c, p, std::forward<F>(f));
    case RateKind::visit_count:
      break;
  }
  return make_and_call<Explorer, VisitCountRate>(c, p, std::forward<F>(f));
}

}  // namespace factory_detail

/// Calls `f(trainer)` with a freshly built trainer of the concrete type `config` names and
/// returns what f returns (every instantiation of f must return the same type). Throws
/// InvalidParameter naming the field when `config` is invalid.
template <class F>
decltype(auto) with_trainer(const LearnerConfig& config, const TrainerParams& params, F&& f) {
  using namespace factory_detail;
  switch (config.explorer) {
    case ExplorerKind::random:
      return pick_rate<UniformRandomExplorer>(config, params, std::forward<F>(f));
    case ExplorerKind::least_visited:
      return pick_rate<LeastVisitedExplorer>(config, params, std::forward<F>(f));
    case ExplorerKind::count_bonus:
      return pick_rate<CountBonusExplorer>(config, params, std::forward<F>(f));
    case ExplorerKind::directed:
      return pick_rate<DirectedExplorer>(config, params, std::forward<F>(f));
    case ExplorerKind::epsilon_greedy:
      break;
  }
  return pick_rate<EpsilonGreedyExplorer>(config, params, std::forward<F>(f));
}

}  // namespace qrecover
