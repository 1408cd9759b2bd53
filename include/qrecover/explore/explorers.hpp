// Explorers: which action to take in a state. Each is a small value type with
//
//   void validate() const;                         throws InvalidParameter naming field and value
//   void begin_episode(std::size_t episode);       before each episode, with the number of
//                                                  completed training episodes
//   std::size_t choose(const Table&, std::size_t state, G& rng) const;   on every step
//
// (the concept qrecover::Explorer). Schedules are evaluated in begin_episode(), once per
// episode, so choose() does only the draws a choice needs. No virtual calls.
#pragma once

#include "qrecover/concepts.hpp"
#include "qrecover/detail/best_index.hpp"
#include "qrecover/error.hpp"
#include "qrecover/random.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace qrecover {

/// Every action equally likely (the seed's basic exploration).
struct UniformRandomExplorer {
  void validate() const {}
  void begin_episode(std::size_t /*training_episodes_before*/) noexcept {}
  template <QRECOVER_CONCEPT(ValueTable) Table, QRECOVER_CONCEPT(RandomGenerator) G>
  std::size_t choose(const Table& table, std::size_t /*state*/, G& rng) const noexcept {
    return uniform_index(rng, static_cast<std::uint32_t>(table.actions()));
  }
};

/// The action updated least often in this state, ties broken at random (the seed's optimised
/// exploration): every action is tried once before any is tried twice.
struct LeastVisitedExplorer {
  void validate() const {}
  void begin_episode(std::size_t /*training_episodes_before*/) noexcept {}
  template <QRECOVER_CONCEPT(ValueTable) Table, QRECOVER_CONCEPT(RandomGenerator) G>
  std::size_t choose(const Table& table, std::size_t state, G& rng) const {
    return table.least_visited_action(state, rng);
  }
};

/// The best known action, ties broken at random (evaluation). tried_only: the best among the
/// actions updated at least once in the state (QTable::greedy_tried_action).
struct GreedyExplorer {
  bool tried_only = false;

  void validate() const {}
  void begin_episode(std::size_t /*training_episodes_before*/) noexcept {}
  template <QRECOVER_CONCEPT(ValueTable) Table, QRECOVER_CONCEPT(RandomGenerator) G>
  std::size_t choose(const Table& table, std::size_t state, G& rng) const {
    return tried_only ? table.greedy_tried_action(state, rng) : table.greedy_action(state, rng);
  }
};

/// A count bonus (UCB-style): the action with the largest Q(s, a) + bonus / sqrt(1 + n(s, a)),
/// n the updates of the pair; ties drawn at random. Untried actions carry the whole bonus, and
/// it shrinks as a pair is learnt, so exploration fades where the values are known.
struct CountBonusExplorer {
  double bonus = 1.0;

  void validate() const {
    require_parameter(std::isfinite(bonus) && bonus >= 0.0, "CountBonusExplorer.bonus", bonus,
                      "must be finite and >= 0");
  }
  void begin_episode(std::size_t /*training_episodes_before*/) noexcept {}
  template <QRECOVER_CONCEPT(ValueTable) Table, QRECOVER_CONCEPT(RandomGenerator) G>
  std::size_t choose(const Table& table, std::size_t state, G& rng) const {
    return detail::best_index(
        table.actions(),
        [&](std::size_t a) {
          const double n = static_cast<double>(table.visits(state, a));
          return table.value(state, a) + bonus / std::sqrt(1.0 + n);
        },
        [](double x, double y) { return x > y; }, rng);
  }
};

/// Directed exploration toward the least-learnt successor states (the seed report's future-work
/// idea): with transition counts N(s, a, s') it picks the largest
///   Q(s, a) + bonus * sum_s' N(s, a, s') / N(s, a) / sqrt(1 + n(s')),
/// n(s') the updates made in s'; a pair never tried counts as leading to a state never learnt.
/// The trainer sizes it once (reserve) and shows it every transition it learns from (observe).
class DirectedExplorer {
public:
  double bonus = 1.0;

  DirectedExplorer() = default;
  explicit DirectedExplorer(double b) noexcept : bonus(b) {}

  void validate() const {
    require_parameter(std::isfinite(bonus) && bonus >= 0.0, "DirectedExplorer.bonus", bonus,
                      "must be finite and >= 0");
  }
  void begin_episode(std::size_t /*training_episodes_before*/) noexcept {}

  /// Allocates the counts; before any step.
  void reserve(std::size_t states, std::size_t actions) {
    states_ = states;
    actions_ = actions;
    transitions_.assign(states * actions * states, 0);
    tried_.assign(states * actions, 0);
    novelty_.assign(states, 1.0);
  }
  void observe(std::size_t state, std::size_t action, std::size_t next_state) noexcept {
    if (state < states_ && action < actions_ && next_state < states_) {
      ++transitions_[(state * actions_ + action) * states_ + next_state];
      ++tried_[state * actions_ + action];
    }
  }

  /// Learning re-opens (Trainer::reopen_learning): every transition count is scaled by `keep`
  /// in [0, 1], as the table's visit counts are, so the bonus again points at what changed.
  void reopen(double keep) noexcept {
    for (std::size_t pair = 0; pair < tried_.size(); ++pair) {
      std::uint64_t kept = 0;
      for (std::size_t next = 0; next < states_; ++next) {
        std::uint64_t& n = transitions_[pair * states_ + next];
        n = static_cast<std::uint64_t>(std::floor(static_cast<double>(n) * keep));
        kept += n;
      }
      tried_[pair] = kept;  // the row's sum, so the expected novelty stays a mean
    }
  }

  /// Transitions observed from (state, action).
  std::uint64_t tried(std::size_t state, std::size_t action) const {
    return state < states_ && action < actions_ ? tried_[state * actions_ + action] : 0;
  }

  template <QRECOVER_CONCEPT(ValueTable) Table, QRECOVER_CONCEPT(RandomGenerator) G>
  std::size_t choose(const Table& table, std::size_t state, G& rng) const {
    if (states_ != table.states() || actions_ != table.actions()) {
      throw_invalid_input(
          "DirectedExplorer table size", fmt::format("{} x {}", table.states(), table.actions()),
          fmt::format("must be the {} x {} it was reserved for", states_, actions_));
    }
    for (std::size_t s = 0; s < states_; ++s) {
      std::uint64_t learnt = 0;
      for (std::size_t a = 0; a < actions_; ++a) {
        learnt += table.visits(s, a);
      }
      novelty_[s] = 1.0 / std::sqrt(1.0 + static_cast<double>(learnt));
    }
    return detail::best_index(
        actions_,
        [&](std::size_t a) {
          const std::uint64_t n = tried_[state * actions_ + a];
          double expected = 1.0;  // never tried: a state never learnt
          if (n > 0) {
            expected = 0.0;
            const std::uint64_t* row = &transitions_[(state * actions_ + a) * states_];
            for (std::size_t next = 0; next < states_; ++next) {
              expected += static_cast<double>(row[next]) * novelty_[next];
            }
            expected /= static_cast<double>(n);
          }
          return table.value(state, a) + bonus * expected;
        },
        [](double x, double y) { return x > y; }, rng);
  }

private:
  std::size_t states_ = 0;
  std::size_t actions_ = 0;
  std::vector<std::uint64_t> transitions_;  ///< N(s, a, s'), row-major
  std::vector<std::uint64_t> tried_;        ///< N(s, a)
  mutable std::vector<double> novelty_;     ///< 1 / sqrt(1 + n(s')), refreshed per choice
};

/// epsilon(episode) = max(min, start * decay^episode).
struct EpsilonSchedule {
  double start = 0.3;
  double decay = 0.85;
  double min = 0.02;

  void validate() const {
    require_parameter(std::isfinite(start) && start >= 0.0 && start <= 1.0, "EpsilonSchedule.start",
                      start, "must be in [0, 1]");
    require_parameter(std::isfinite(decay) && decay > 0.0 && decay <= 1.0, "EpsilonSchedule.decay",
                      decay, "must be in (0, 1]");
    require_parameter(std::isfinite(min) && min >= 0.0 && min <= start, "EpsilonSchedule.min", min,
                      fmt::format("must be in [0, start = {}]", start));
  }
  double epsilon(std::size_t episode) const noexcept {
    return std::max(min, start * std::pow(decay, static_cast<double>(episode)));
  }
};

/// With probability epsilon a uniformly random action, otherwise the greedy one; epsilon is
/// schedule.epsilon(episode) for the episode begun last (episode 0 before any).
struct EpsilonGreedyExplorer {
  EpsilonSchedule schedule{};

  EpsilonGreedyExplorer() = default;
  explicit EpsilonGreedyExplorer(EpsilonSchedule s) noexcept : schedule(s) {}

  void validate() const { schedule.validate(); }
  /// A change to `schedule` takes effect here.
  void begin_episode(std::size_t training_episodes_before) noexcept {
    epsilon_ = schedule.epsilon(training_episodes_before);
  }
  template <QRECOVER_CONCEPT(ValueTable) Table, QRECOVER_CONCEPT(RandomGenerator) G>
  std::size_t choose(const Table& table, std::size_t state, G& rng) const {
    if (uniform01(rng) < epsilon_) {
      return uniform_index(rng, static_cast<std::uint32_t>(table.actions()));
    }
    return table.greedy_action(state, rng);
  }
  /// The epsilon that choose() uses now.
  double epsilon() const noexcept { return epsilon_; }

private:
  double epsilon_ = schedule.epsilon(0);
};

}  // namespace qrecover
