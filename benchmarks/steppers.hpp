// One full learning step of the toy environment, twice: by hand with plain arrays (the floor)
// and through qrecover's public types. Both draw the same random numbers and must leave the
// same table as the reference replay.
#pragma once

#include "plain.hpp"
#include "reference.hpp"

#include <qrecover/qrecover.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace qrbench {

/// The qrecover explorer that each hand-written ExplorerKind is measured against.
template <ExplorerKind K>
struct LibraryExplorerOf;
template <>
struct LibraryExplorerOf<ExplorerKind::uniform> {
  using type = qrecover::UniformRandomExplorer;
};
template <>
struct LibraryExplorerOf<ExplorerKind::least_visited> {
  using type = qrecover::LeastVisitedExplorer;
};
template <>
struct LibraryExplorerOf<ExplorerKind::epsilon_greedy> {
  using type = qrecover::EpsilonGreedyExplorer;
};
template <>
struct LibraryExplorerOf<ExplorerKind::greedy> {
  using type = qrecover::GreedyExplorer;
};
template <ExplorerKind K>
using LibraryExplorer = typename LibraryExplorerOf<K>::type;

// ---------------------------------------------------------------------------------------------
// Hand-written: compile-time sizes, C arrays, no checks.

template <int A>
std::size_t raw_greedy(const double (&row)[A], PlainRng& rng) {
  std::size_t best = 0;
  double best_value = row[0];
  std::uint32_t ties = 1;
  for (int a = 1; a < A; ++a) {
    if (row[a] > best_value) {
      best_value = row[a];
      best = static_cast<std::size_t>(a);
      ties = 1;
    } else if (row[a] == best_value) {
      ++ties;
      if (rng.index(ties) == 0) {
        best = static_cast<std::size_t>(a);
      }
    }
  }
  return best;
}

template <int A>
std::size_t raw_least_visited(const std::uint64_t (&row)[A], PlainRng& rng) {
  std::size_t best = 0;
  std::uint64_t fewest = row[0];
  std::uint32_t ties = 1;
  for (int a = 1; a < A; ++a) {
    if (row[a] < fewest) {
      fewest = row[a];
      best = static_cast<std::size_t>(a);
      ties = 1;
    } else if (row[a] == fewest) {
      ++ties;
      if (rng.index(ties) == 0) {
        best = static_cast<std::size_t>(a);
      }
    }
  }
  return best;
}

template <int A>
double raw_max(const double (&row)[A]) {
  double m = row[0];
  for (int a = 1; a < A; ++a) {
    m = row[a] > m ? row[a] : m;
  }
  return m;
}

template <int Bins = kAngleBins>
std::size_t raw_bin(double angle, const double* edges) {
  std::size_t bin = 0;
  for (int i = 0; i < Bins - 1; ++i) {
    bin += static_cast<std::size_t>(angle >= edges[i]);
  }
  return bin;
}

template <int S, int A>
struct RawTable {
  alignas(64) double q[S][A] = {};
  alignas(64) std::uint64_t n[S][A] = {};

  void update(std::size_t s, std::size_t a, double reward, std::size_t next) {
    const double bootstrap = kGamma * raw_max(q[next]);
    const double old = q[s][a];
    const double td = reward + bootstrap - old;
    const double alpha = 1.0 / (1.0 + static_cast<double>(n[s][a]++));
    q[s][a] = old + alpha * td;
  }
  bool matches(const PlainTable& t) const {
    for (int s = 0; s < S; ++s) {
      for (int a = 0; a < A; ++a) {
        const std::size_t i = static_cast<std::size_t>(s) * A + static_cast<std::size_t>(a);
        if (q[s][a] != t.q[i] || n[s][a] != t.n[i]) {
          return false;
        }
      }
    }
    return true;
  }
};

template <int A, ExplorerKind K>
std::size_t raw_choose(const double (&q)[A], const std::uint64_t (&n)[A], double epsilon,
                       PlainRng& rng) {
  if constexpr (K == ExplorerKind::uniform) {
    return rng.index(A);
  } else if constexpr (K == ExplorerKind::least_visited) {
    return raw_least_visited(n, rng);
  } else if constexpr (K == ExplorerKind::epsilon_greedy) {
    if (rng.unit() < epsilon) {
      return rng.index(A);
    }
    return raw_greedy(q, rng);
  } else {
    return raw_greedy(q, rng);
  }
}

template <int A, bool PreviousActionInState, ExplorerKind K, int Bins = kAngleBins>
class RawStepper {
public:
  static constexpr int S = PreviousActionInState ? Bins * A : Bins;

  RawStepper() : rng_(kSeed), epsilon_(plain_epsilon()) {
    const std::vector<double> noise = make_noise(kSeed + 1);
    const std::vector<double> turn = turn_rates_rad(A);
    for (std::size_t i = 0; i < kStreamSize; ++i) {
      noise_[i] = noise[i];
    }
    for (int a = 0; a < A; ++a) {
      turn_[a] = turn[static_cast<std::size_t>(a)];
    }
    const std::vector<double> edges = angle_edges_rad(Bins);
    for (int i = 0; i < Bins - 1; ++i) {
      edges_[i] = edges[static_cast<std::size_t>(i)];
    }
    state_ = raw_bin<Bins>(angle_, edges_) * (PreviousActionInState ? A : 1);
  }

  void step() {
    const std::size_t action = raw_choose<A, K>(table_.q[state_], table_.n[state_], epsilon_, rng_);
    angle_ = toy_next_angle(angle_, turn_[action], noise_[t_++ & kStreamMask]);
    const std::size_t bin = raw_bin<Bins>(angle_, edges_);
    const std::size_t next = PreviousActionInState ? bin * A + action : bin;
    const double reward = -std::fabs(0.5 * (Bins - 1) - static_cast<double>(bin));
    table_.update(state_, action, reward, next);
    state_ = next;
  }

  bool matches(StepOutcome& ref) {
    return table_.matches(ref.table) && rng_.next() == ref.rng.next();
  }

private:
  RawTable<S, A> table_;
  double noise_[kStreamSize];
  double turn_[A];
  double edges_[Bins - 1];
  PlainRng rng_;
  double epsilon_;
  double angle_ = 0.0;
  std::size_t state_ = 0;
  std::uint64_t t_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Through qrecover: encoder, explorer, learner, reward and table are the library's own types.

template <class Table>
bool table_matches(const Table& table, const PlainTable& t) {
  if (table.states() != t.states || table.actions() != t.actions) {
    return false;
  }
  for (std::size_t s = 0; s < t.states; ++s) {
    for (std::size_t a = 0; a < t.actions; ++a) {
      const std::size_t i = s * t.actions + a;
      if (table.value(s, a) != t.q[i] || table.visits(s, a) != t.n[i]) {
        return false;
      }
    }
  }
  return true;
}

template <class Encoder, class Actions, class Explorer, class Table>
class LibraryStepper {
public:
  LibraryStepper(Encoder encoder, Actions actions)
      : encoder_(std::move(encoder)),
        actions_(std::move(actions)),
        learner_(qrecover::QLearningParams{kGamma}, qrecover::VisitCountRate{}),
        table_(encoder_.state_count(), actions_.size()),
        rng_(kSeed),
        noise_(make_noise(kSeed + 1)) {
    state_ = encoder_.encode(obs_).state;
    explorer_.begin_episode(kEpisode);
  }

  void step() {
    const std::size_t action = explorer_.choose(table_, state_, rng_);
    // The environment updates the observation in place, as a robot's state would change:
    // copying a whole Observation per step stalls on store forwarding, which is no cost of
    // qrecover's.
    obs_.combined_angle =
        toy_next_angle(obs_.combined_angle, actions_[action].angular, noise_[t_++ & kStreamMask]);
    obs_.previous_action = action;
    const qrecover::EncodedState next = encoder_.encode(obs_);
    const double reward =
        reward_(qrecover::RewardInput{obs_, next, encoder_.angle_bin_count(), action});
    learner_.update(table_, qrecover::Transition{state_, action, reward, next.state, false},
                    kEpisode);
    state_ = next.state;
  }

  bool matches(StepOutcome& ref) {
    return table_matches(table_, ref.table) && rng_() == ref.rng.next();
  }

private:
  Encoder encoder_;
  Actions actions_;
  Explorer explorer_{};
  qrecover::QLearner<qrecover::VisitCountRate> learner_;
  qrecover::CentredBinReward reward_{};
  Table table_;
  qrecover::Rng rng_;
  std::vector<double> noise_;
  qrecover::Observation obs_{};
  std::size_t state_ = 0;
  std::uint64_t t_ = 0;
};

}  // namespace qrbench
