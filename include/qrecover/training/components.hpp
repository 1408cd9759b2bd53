// The trainer's components (policy-based design): which actions, explorer, learning-rate
// schedule, reward, state encoder and random generator a Trainer<C> is made of.
#pragma once

#include "qrecover/action/action_set.hpp"
#include "qrecover/explore/explorers.hpp"
#include "qrecover/learning/learning_rate.hpp"
#include "qrecover/learning/reward.hpp"
#include "qrecover/random.hpp"
#include "qrecover/state/state_encoder.hpp"

namespace qrecover {

/// The trainer's components, each a type with a default (the seed's optimised learner). To swap
/// one alone, derive and override it:
///
///   struct Mine : qrecover::DefaultComponents {
///     using Explorer = qrecover::EpsilonGreedyExplorer;
///   };
///   qrecover::Trainer<Mine> trainer(params, qrecover::seed_actions(), {epsilon_schedule});
///
/// The constructor takes the component values in this order, each defaulted.
struct DefaultComponents {
  using Actions = SeedActionSet;          ///< the velocity commands (ActionSet<N>)
  using Explorer = LeastVisitedExplorer;  ///< how training episodes choose
  using Rate = VisitCountRate;            ///< the learning-rate schedule
  using Reward = CentredBinReward;        ///< what a transition is worth
  using Encoder = AngleState<>;           ///< from an observation to a table row
  using Generator = Rng;                  ///< every random draw, from TrainerParams::seed
};

/// The same, from positional types, for a one-line alias (the order of DefaultComponents).
template <class ActionsT, class ExplorerT, class RateT, class RewardT = CentredBinReward,
          class EncoderT = AngleState<>, class GeneratorT = Rng>
struct Components {
  using Actions = ActionsT;
  using Explorer = ExplorerT;
  using Rate = RateT;
  using Reward = RewardT;
  using Encoder = EncoderT;
  using Generator = GeneratorT;
};

}  // namespace qrecover
