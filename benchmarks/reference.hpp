// The reference replays: the simplest code that does what a benchmark claims to do, run after
// the timed loop over the same number of steps from the same seed. A benchmark whose tables (or
// choice counts) differ from its replay did not do the work it timed and reports an error.
#pragma once

#include "plain.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace qrbench {

/// A table in the simplest form: row-major vectors.
struct PlainTable {
  std::size_t states = 0;
  std::size_t actions = 0;
  std::vector<double> q;
  std::vector<std::uint64_t> n;

  PlainTable(std::size_t s, std::size_t a) : states(s), actions(a), q(s * a, 0.0), n(s * a, 0) {}
  double& value(std::size_t s, std::size_t a) { return q[s * actions + a]; }
  std::uint64_t& visits(std::size_t s, std::size_t a) { return n[s * actions + a]; }
};

/// Fills a table with values and visit counts from a small set, so that ties are common and
/// every tie-break path is exercised.
inline void fill_with_ties(PlainTable& t, std::uint64_t seed) {
  PlainRng rng(seed);
  for (auto& v : t.q) {
    v = -0.25 * static_cast<double>(rng.index(8));
  }
  for (auto& v : t.n) {
    v = rng.index(4);
  }
}

inline std::size_t reference_greedy(PlainTable& t, std::size_t s, PlainRng& rng) {
  std::size_t best = 0;
  std::uint32_t ties = 1;
  for (std::size_t a = 1; a < t.actions; ++a) {
    if (t.value(s, a) > t.value(s, best)) {
      best = a;
      ties = 1;
    } else if (t.value(s, a) == t.value(s, best)) {
      ++ties;
      if (rng.index(ties) == 0) {
        best = a;
      }
    }
  }
  return best;
}

inline std::size_t reference_least_visited(PlainTable& t, std::size_t s, PlainRng& rng) {
  std::size_t best = 0;
  std::uint32_t ties = 1;
  for (std::size_t a = 1; a < t.actions; ++a) {
    if (t.visits(s, a) < t.visits(s, best)) {
      best = a;
      ties = 1;
    } else if (t.visits(s, a) == t.visits(s, best)) {
      ++ties;
      if (rng.index(ties) == 0) {
        best = a;
      }
    }
  }
  return best;
}

inline std::size_t reference_choose(ExplorerKind kind, PlainTable& t, std::size_t s,
                                    PlainRng& rng) {
  const auto actions = static_cast<std::uint32_t>(t.actions);
  switch (kind) {
    case ExplorerKind::uniform:
      return rng.index(actions);
    case ExplorerKind::least_visited:
      return reference_least_visited(t, s, rng);
    case ExplorerKind::epsilon_greedy:
      if (rng.unit() < plain_epsilon()) {
        return rng.index(actions);
      }
      return reference_greedy(t, s, rng);
    case ExplorerKind::greedy:
      return reference_greedy(t, s, rng);
  }
  return 0;
}

inline double reference_max(PlainTable& t, std::size_t s) {
  double m = t.value(s, 0);
  for (std::size_t a = 1; a < t.actions; ++a) {
    if (t.value(s, a) > m) {
      m = t.value(s, a);
    }
  }
  return m;
}

/// Q(s,a) += alpha (r + gamma max Q(s',.) - Q(s,a)) with alpha = 1 / (1 + earlier visits).
inline void reference_update(PlainTable& t, std::size_t s, std::size_t a, double r,
                             std::size_t next) {
  const double bootstrap = kGamma * reference_max(t, next);
  const double old = t.value(s, a);
  const double td = r + bootstrap - old;
  const double alpha = 1.0 / (1.0 + static_cast<double>(t.visits(s, a)));
  ++t.visits(s, a);
  t.value(s, a) = old + alpha * td;
}

inline std::size_t reference_bin(double angle, const std::vector<double>& edges) {
  std::size_t bin = 0;
  while (bin < edges.size() && angle >= edges[bin]) {
    ++bin;
  }
  return bin;
}
inline std::size_t reference_bin(double angle) {
  static const std::vector<double> edges = angle_edges_rad(kAngleBins);
  return reference_bin(angle, edges);
}

/// What a step benchmark runs: seed-sized or latency-augmented state, and its explorer.
struct StepSpec {
  std::size_t actions = 9;
  bool previous_action_in_state = false;  // state = angle bin * actions + previous action
  ExplorerKind explorer = ExplorerKind::least_visited;
  std::size_t angle_bins = kAngleBins;

  std::size_t states() const {
    return previous_action_in_state ? angle_bins * actions : angle_bins;
  }
};

struct StepOutcome {
  PlainTable table;
  PlainRng rng;
};

/// `steps` learning steps of the toy environment, starting from angle 0 and previous action 0.
inline StepOutcome reference_steps(const StepSpec& spec, std::uint64_t steps) {
  StepOutcome out{PlainTable(spec.states(), spec.actions), PlainRng(kSeed)};
  const std::vector<double> noise = make_noise(kSeed + 1);
  const std::vector<double> turn = turn_rates_rad(spec.actions);
  const std::vector<double> edges = angle_edges_rad(static_cast<int>(spec.angle_bins));
  double angle = 0.0;
  std::size_t state = spec.previous_action_in_state ? reference_bin(angle, edges) * spec.actions
                                                    : reference_bin(angle, edges);
  for (std::uint64_t t = 0; t < steps; ++t) {
    const std::size_t action = reference_choose(spec.explorer, out.table, state, out.rng);
    angle = toy_next_angle(angle, turn[action], noise[t & kStreamMask]);
    const std::size_t bin = reference_bin(angle, edges);
    const std::size_t next = spec.previous_action_in_state ? bin * spec.actions + action : bin;
    const double reward =
        -std::fabs(0.5 * static_cast<double>(spec.angle_bins - 1) - static_cast<double>(bin));
    reference_update(out.table, state, action, reward, next);
    state = next;
  }
  return out;
}

}  // namespace qrbench
