// Builds a trainer of a type the caller names from a LearnerConfig: each component from the
// fields of its kind, after checking that the config asks for that kind (and size). The named
// trainers (seed_trainers.hpp) and with_trainer's run-time dispatch (with_trainer.hpp) are both
// built here, so one config gives the same learner whichever way it is built.
//
//   qrecover::presets::BestTrainer t = qrecover::make_trainer<qrecover::presets::BestTrainer>(
//       config, /*random_seed=*/42);
#pragma once

#include "qrecover/action/action_set.hpp"
#include "qrecover/config/learner_config.hpp"
#include "qrecover/dimension.hpp"
#include "qrecover/error.hpp"
#include "qrecover/explore/explorers.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/learning/learning_rate.hpp"
#include "qrecover/learning/reward.hpp"
#include "qrecover/state/edge_binner.hpp"
#include "qrecover/state/state_encoder.hpp"
#include "qrecover/training/trainer.hpp"

#include <fmt/format.h>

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

/// A trainer whose sizes, reward and state kind are run-time values (with_trainer's).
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

/// Each component from a config, chosen by the component's type (the tag). A type of your own
/// can join by an overload in its namespace, found by argument-dependent lookup.
namespace from_config {

template <class T>
struct Tag {};

/// Refuses a config whose `field` is not the kind the trainer type is made of.
template <class Kind>
void require_kind(const char* field, Kind asked, Kind built) {
  require_parameter(asked == built, fmt::format("LearnerConfig.{}", field), to_string(asked),
                    fmt::format("the trainer type is built with {} {}", field, to_string(built)));
}

inline UniformRandomExplorer component(Tag<UniformRandomExplorer>, const LearnerConfig& c) {
  require_kind("explorer", c.explorer, ExplorerKind::random);
  return {};
}
inline LeastVisitedExplorer component(Tag<LeastVisitedExplorer>, const LearnerConfig& c) {
  require_kind("explorer", c.explorer, ExplorerKind::least_visited);
  return {};
}
inline CountBonusExplorer component(Tag<CountBonusExplorer>, const LearnerConfig& c) {
  require_kind("explorer", c.explorer, ExplorerKind::count_bonus);
  return c.count_bonus;
}
inline DirectedExplorer component(Tag<DirectedExplorer>, const LearnerConfig& c) {
  require_kind("explorer", c.explorer, ExplorerKind::directed);
  return DirectedExplorer{c.count_bonus.bonus};
}
inline EpsilonGreedyExplorer component(Tag<EpsilonGreedyExplorer>, const LearnerConfig& c) {
  require_kind("explorer", c.explorer, ExplorerKind::epsilon_greedy);
  return EpsilonGreedyExplorer{c.epsilon};
}

inline ConstantRate component(Tag<ConstantRate>, const LearnerConfig& c) {
  require_kind("rate", c.rate, RateKind::constant);
  return c.constant_rate;
}
inline EpisodeDecayRate component(Tag<EpisodeDecayRate>, const LearnerConfig& c) {
  require_kind("rate", c.rate, RateKind::episode_decay);
  return c.decay_rate;
}
inline VisitCountRate component(Tag<VisitCountRate>, const LearnerConfig& c) {
  require_kind("rate", c.rate, RateKind::visit_count);
  return c.visit_rate;
}

inline CombinedAngleReward combined_angle_reward(const LearnerConfig& c) {
  return CombinedAngleReward{deg_to_rad(c.reward_scale_deg)};
}
inline CentredBinReward component(Tag<CentredBinReward>, const LearnerConfig& c) {
  require_kind("reward", c.reward, RewardKind::centred_bin);
  return {};
}
inline CombinedAngleReward component(Tag<CombinedAngleReward>, const LearnerConfig& c) {
  require_kind("reward", c.reward, RewardKind::combined_angle);
  return combined_angle_reward(c);
}
inline ConfigReward component(Tag<ConfigReward>, const LearnerConfig& c) {
  return ConfigReward{c.reward, combined_angle_reward(c)};
}

template <int Bins>
AngleState<EdgeBinner<Bins>> component(Tag<AngleState<EdgeBinner<Bins>>>, const LearnerConfig& c) {
  require_kind("state", c.state, StateKind::angle);
  require_count<Bins>("LearnerConfig bins (bin_edges_deg.size() + 1)", c.angle_bin_count());
  return AngleState<EdgeBinner<Bins>>(
      EdgeBinner<Bins>(edge_binner_from_degrees(c.bin_edges_deg).edges()));
}
inline ConfigEncoder component(Tag<ConfigEncoder>, const LearnerConfig& c) {
  return ConfigEncoder(c.state, edge_binner_from_degrees(c.bin_edges_deg), c.action_count());
}

template <int N>
ActionSet<N> component(Tag<ActionSet<N>>, const LearnerConfig& c) {
  require_count<N>("LearnerConfig.actions_deg_s.size()", c.action_count());
  return ActionSet<N>::from_angular_deg(c.actions_deg_s, c.speed_m_s);
}

template <class T>
T make(const LearnerConfig& c) {
  return component(Tag<T>{}, c);
}

}  // namespace from_config

/// A trainer of type TrainerT learning as `config` says, with `params` (trainer_params(config,
/// ...)); throws InvalidParameter naming the field when the config is invalid, handles latency
/// without being told it (require_latency_told), or asks for another kind or size than TrainerT
/// is made of.
template <class TrainerT>
TrainerT make_trainer(const LearnerConfig& config, const TrainerParams& params) {
  config.validate();
  require_latency_told(config);
  using T = TrainerT;
  // Named first, so the refusals come in the order of the arguments.
  auto actions = from_config::make<typename T::Actions>(config);
  auto explorer = from_config::make<typename T::Explorer>(config);
  auto rate = from_config::make<typename T::Rate>(config);
  auto reward = from_config::make<typename T::Reward>(config);
  auto encoder = from_config::make<typename T::Encoder>(config);
  return TrainerT(params, std::move(actions), std::move(explorer), std::move(rate),
                  std::move(reward), std::move(encoder));
}

/// The same with the parameters a config, an episode definition and a seed give.
template <class TrainerT>
TrainerT make_trainer(const LearnerConfig& config, std::uint64_t random_seed,
                      const EpisodeSettings& episode = {}) {
  return make_trainer<TrainerT>(config, trainer_params(config, episode, random_seed));
}

}  // namespace qrecover
