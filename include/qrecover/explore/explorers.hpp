// Explorers: which action to take in a state. Each is a small value type whose choose() takes
// the table, the state, the number of completed training episodes and the caller's generator.
// No virtual calls and at most the draws a choice needs.
#pragma once

#include "qrecover/error.hpp"
#include "qrecover/random.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__cpp_concepts) && __cpp_concepts >= 201907L
#include <concepts>
#endif

namespace qrecover {

#if defined(__cpp_concepts) && __cpp_concepts >= 201907L
template <class E, class Table, class G>
concept Explorer = requires(const E& e, const Table& table, std::size_t state, std::size_t episode,
                            G& rng) {
  { e.choose(table, state, episode, rng) } -> std::convertible_to<std::size_t>;
  e.validate();
};
#endif

/// Every action equally likely (the seed's basic exploration).
struct UniformRandomExplorer {
  void validate() const {}
  template <class Table, class G>
  std::size_t choose(const Table& table, std::size_t /*state*/, std::size_t /*episode*/,
                     G& rng) const noexcept {
    return uniform_index(rng, static_cast<std::uint32_t>(table.actions()));
  }
};

/// The action updated least often in this state, ties broken at random (the seed's optimised
/// exploration): every action is tried once before any is tried twice.
struct LeastVisitedExplorer {
  void validate() const {}
  template <class Table, class G>
  std::size_t choose(const Table& table, std::size_t state, std::size_t /*episode*/, G& rng) const {
    return table.least_visited_action(state, rng);
  }
};

/// The best known action, ties broken at random (evaluation).
struct GreedyExplorer {
  void validate() const {}
  template <class Table, class G>
  std::size_t choose(const Table& table, std::size_t state, std::size_t /*episode*/, G& rng) const {
    return table.greedy_action(state, rng);
  }
};

/// epsilon(episode) = max(min, start * decay^episode).
struct EpsilonSchedule {
  double start = 0.3;
  double decay = 0.85;
  double min = 0.02;

  void validate() const {
    detail::require_parameter(std::isfinite(start) && start >= 0.0 && start <= 1.0,
                              "EpsilonSchedule.start", start, "must be in [0, 1]");
    detail::require_parameter(std::isfinite(decay) && decay > 0.0 && decay <= 1.0,
                              "EpsilonSchedule.decay", decay, "must be in (0, 1]");
    detail::require_parameter(std::isfinite(min) && min >= 0.0 && min <= start,
                              "EpsilonSchedule.min", min,
                              fmt::format("must be in [0, start = {}]", start));
  }
  double epsilon(std::size_t episode) const noexcept {
    return std::max(min, start * std::pow(decay, static_cast<double>(episode)));
  }
};

/// With probability epsilon(episode) a uniformly random action, otherwise the greedy one.
struct EpsilonGreedyExplorer {
  EpsilonSchedule schedule{};

  EpsilonGreedyExplorer() = default;
  explicit EpsilonGreedyExplorer(EpsilonSchedule s) noexcept : schedule(s) {}

  void validate() const { schedule.validate(); }
  template <class Table, class G>
  std::size_t choose(const Table& table, std::size_t state, std::size_t episode, G& rng) const {
    if (uniform01(rng) < epsilon(episode)) {
      return uniform_index(rng, static_cast<std::uint32_t>(table.actions()));
    }
    return table.greedy_action(state, rng);
  }

  /// schedule.epsilon(episode), kept for the last episode and schedule asked about: std::pow
  /// on every step would cost more than the rest of the step. The cache makes one explorer
  /// unsafe to share between threads (each trainer has its own).
  double epsilon(std::size_t episode) const noexcept {
    // epsilon is a pure function of these bits, so comparing bits is exact (and cheaper than
    // three floating-point comparisons).
    const Key key{episode, schedule.start, schedule.decay, schedule.min};
    if (std::memcmp(&key, &cache_.key, sizeof(Key)) != 0) {
      cache_ = {key, schedule.epsilon(episode)};
    }
    return cache_.epsilon;
  }

private:
  struct Key {
    std::size_t episode;
    double start, decay, min;
  };
  static_assert(sizeof(Key) == sizeof(std::size_t) + 3 * sizeof(double), "Key has no padding");
  // Starts out holding a real entry (for an invalid schedule), so a hit is never stale.
  struct Cache {
    Key key{static_cast<std::size_t>(-1), -1.0, -1.0, -1.0};
    double epsilon = EpsilonSchedule{-1.0, -1.0, -1.0}.epsilon(static_cast<std::size_t>(-1));
  };
  mutable Cache cache_{};
};

}  // namespace qrecover
