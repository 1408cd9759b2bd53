// Builds the concrete Trainer<...> for a LearnerConfig and hands it to a generic callable.
//
// The explorer and rate kinds are run-time choices, but each combination is its own Trainer
// type: the dispatch happens once, before the first episode, so the step path is fully
// templated (no virtual calls). Sizes are run-time (Dynamic) because bins and actions
// come from flags.
#pragma once

#include "qrecover/action/action_set.hpp"
#include "qrecover/config/learner_config.hpp"
#include "qrecover/explore/explorers.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/learning/learning_rate.hpp"
#include "qrecover/learning/reward.hpp"
#include "qrecover/state/edge_binner.hpp"
#include "qrecover/state/state_encoder.hpp"
#include "qrecover/training/trainer.hpp"

#include <cstddef>
#include <cstdint>
#include <utility>

namespace qrecover {

using ConfigActions = ActionSet<Dynamic>;

/// The state kind is a run-time switch inside one encoder type, as the reward kind is below.
class ConfigEncoder {
public:
  static constexpr int static_states = Dynamic;

  ConfigEncoder(StateKind kind, EdgeBinner<Dynamic> binner, std::size_t action_count)
      : kind_(kind), angle_(binner), with_previous_(std::move(binner), action_count) {}

  std::size_t state_count() const noexcept {
    return kind_ == StateKind::angle ? angle_.state_count() : with_previous_.state_count();
  }
  std::size_t angle_bin_count() const noexcept { return angle_.angle_bin_count(); }
  EncodedState encode(const Observation& obs) const {
    return kind_ == StateKind::angle ? angle_.encode(obs) : with_previous_.encode(obs);
  }
  StateKind kind() const noexcept { return kind_; }

private:
  StateKind kind_;
  AngleState<EdgeBinner<Dynamic>> angle_;
  AngleAndPreviousActionState<EdgeBinner<Dynamic>> with_previous_;
};

/// The reward kind is a run-time switch inside one reward type: a predictable branch per step
/// instead of twice the Trainer instantiations (and compile time).
struct ConfigReward {
  RewardKind kind = RewardKind::centred_bin;
  CombinedAngleReward combined{};

  void validate() const { combined.validate(); }
  double operator()(const RewardInput& in) const noexcept {
    return kind == RewardKind::centred_bin ? CentredBinReward{}(in) : combined(in);
  }
};

template <class Explorer, class Rate>
using ConfigTrainer =
    Trainer<Components<ConfigActions, Explorer, Rate, ConfigReward, ConfigEncoder>>;

/// The trainer parameters a configuration and an episode definition give.
inline TrainerParams trainer_params(const LearnerConfig& config, const EpisodeSettings& episode,
                                    std::uint64_t seed) {
  TrainerParams p;
  static_cast<EpisodeSettings&>(p) = episode;
  static_cast<LearnerSettings&>(p) = config;  // the settings the trainer takes as they are
  p.acceleration = config.acceleration();     // and those in other units
  p.trim = config.trim_params();
  p.seed = seed;
  return p;
}

namespace factory_detail {

template <class Explorer, class Rate, class F>
decltype(auto) make_and_call(const LearnerConfig& c, const TrainerParams& p, Explorer explorer,
                             Rate rate, F&& f) {
  const ConfigReward reward{c.reward, CombinedAngleReward{deg_to_rad(c.reward_scale_deg)}};
  ConfigTrainer<Explorer, Rate> trainer(
      p, ConfigActions::from_angular_deg(c.actions_deg_s, c.speed_m_s), std::move(explorer),
      std::move(rate), reward,
      ConfigEncoder(c.state, edge_binner_from_degrees(c.bin_edges_deg), c.action_count()));
  return std::forward<F>(f)(trainer);
}

template <class Explorer, class F>
decltype(auto) pick_rate(const LearnerConfig& c, const TrainerParams& p, Explorer explorer, F&& f) {
  switch (c.rate) {
    case RateKind::constant:
      return make_and_call(c, p, std::move(explorer), c.constant_rate, std::forward<F>(f));
    case RateKind::episode_decay:
      return make_and_call(c, p, std::move(explorer), c.decay_rate, std::forward<F>(f));
    case RateKind::visit_count:
      break;
  }
  return make_and_call(c, p, std::move(explorer), c.visit_rate, std::forward<F>(f));
}

}  // namespace factory_detail

/// Calls `f(trainer)` with a freshly built trainer of the concrete type `config` names and
/// returns what f returns (every instantiation of f must return the same type).
template <class F>
decltype(auto) with_trainer(const LearnerConfig& config, const TrainerParams& params, F&& f) {
  config.validate();
  switch (config.explorer) {
    case ExplorerKind::random:
      return factory_detail::pick_rate(config, params, UniformRandomExplorer{}, std::forward<F>(f));
    case ExplorerKind::least_visited:
      return factory_detail::pick_rate(config, params, LeastVisitedExplorer{}, std::forward<F>(f));
    case ExplorerKind::count_bonus:
      return factory_detail::pick_rate(config, params, config.count_bonus, std::forward<F>(f));
    case ExplorerKind::directed:
      return factory_detail::pick_rate(config, params, DirectedExplorer{config.count_bonus.bonus},
                                       std::forward<F>(f));
    case ExplorerKind::epsilon_greedy:
      break;
  }
  return factory_detail::pick_rate(config, params, EpsilonGreedyExplorer{config.epsilon},
                                   std::forward<F>(f));
}

}  // namespace qrecover
