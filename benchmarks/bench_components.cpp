// The parts of a step, each hand-written (BM_Raw...) and through qrecover (BM_Library...):
// binning, each explorer's choice, the greedy max, the Bellman update; fixed vs dynamic sizes.
#include "plain.hpp"
#include "reference.hpp"
#include "registry.hpp"
#include "steppers.hpp"

#include <qrecover/qrecover.hpp>

#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace qrbench {
namespace {

using qrecover::Dynamic;

// ----------------------------------------------------------------------------- inputs

/// Combined angles spread over [-0.5, 0.5] rad (about +-29 deg: every seed bin is hit).
std::vector<double> make_angles() {
  PlainRng rng(kSeed + 2);
  std::vector<double> angles(kStreamSize);
  for (double& a : angles) {
    a = rng.unit() - 0.5;
  }
  return angles;
}

std::vector<std::uint32_t> make_indices(std::uint32_t n, std::uint64_t seed) {
  PlainRng rng(seed);
  std::vector<std::uint32_t> out(kStreamSize);
  for (auto& i : out) {
    i = rng.index(n);
  }
  return out;
}

struct PlainTransition {
  std::size_t state, action, next;
  double reward;
};

std::vector<PlainTransition> make_transitions(std::size_t states, std::size_t actions) {
  PlainRng rng(kSeed + 3);
  std::vector<PlainTransition> out(kStreamSize);
  for (auto& t : out) {
    t.state = rng.index(static_cast<std::uint32_t>(states));
    t.action = rng.index(static_cast<std::uint32_t>(actions));
    t.next = rng.index(static_cast<std::uint32_t>(states));
    t.reward = -0.5 * static_cast<double>(rng.index(10));
  }
  return out;
}

template <class Table>
void copy_into(Table& table, const PlainTable& t) {
  for (std::size_t s = 0; s < t.states; ++s) {
    for (std::size_t a = 0; a < t.actions; ++a) {
      table.set_value(s, a, t.q[s * t.actions + a]);
      table.set_visits(s, a, t.n[s * t.actions + a]);
    }
  }
}

PlainTable tied_table(std::size_t states, std::size_t actions) {
  PlainTable t(states, actions);
  fill_with_ties(t, kSeed + 4);
  return t;
}

std::string size_name(std::size_t states, std::size_t actions) {
  return std::to_string(states) + "x" + std::to_string(actions);
}

// ----------------------------------------------------------------------------- binning

/// Counts per bin of the first n stream entries, by whole cycles of the stream.
template <class BinOf>
std::vector<std::uint64_t> reference_histogram(std::size_t bins, std::uint64_t n, BinOf bin_of) {
  std::vector<std::uint64_t> hist(bins, 0);
  for (std::size_t i = 0; i < kStreamSize; ++i) {
    const std::uint64_t times = n / kStreamSize + (i < n % kStreamSize ? 1U : 0U);
    hist[bin_of(i)] += times;
  }
  return hist;
}

template <class Bin>
void time_binning(benchmark::State& state, std::size_t bins, Bin bin, bool with_previous) {
  const std::vector<double> angles = make_angles();
  const std::vector<std::uint32_t> previous = make_indices(27, kSeed + 5);
  std::vector<std::uint64_t> hist(bins, 0);
  std::uint64_t t = 0;
  benchmark::DoNotOptimize(hist.data());
  for (auto _ : state) {
    ++hist[bin(angles[t & kStreamMask], previous[t & kStreamMask])];
    ++t;
    benchmark::ClobberMemory();
  }
  const auto expected = reference_histogram(bins, t, [&](std::size_t i) {
    return reference_bin(angles[i]) * (with_previous ? 27 : 1) + (with_previous ? previous[i] : 0);
  });
  report_verified(state, hist == expected, "bin counts differ from the reference replay");
  state.SetItemsProcessed(state.iterations());
}

void register_binning() {
  benchmark::RegisterBenchmark("BM_RawBin/10", [](benchmark::State& state) {
    const double* edges = seed_edges();
    time_binning(
        state, 10, [edges](double angle, std::uint32_t) { return raw_bin(angle, edges); }, false);
  });
  benchmark::RegisterBenchmark("BM_LibraryBin/10", [](benchmark::State& state) {
    const qrecover::SeedBinner binner = qrecover::seed_binner();
    time_binning(
        state, 10, [&binner](double angle, std::uint32_t) { return binner.bin(angle); }, false);
  });
  benchmark::RegisterBenchmark("BM_LibraryBin/10/dynamic", [](benchmark::State& state) {
    const auto fixed = qrecover::seed_binner().edges();
    const qrecover::EdgeBinner<Dynamic> binner(std::vector<double>(fixed.begin(), fixed.end()));
    time_binning(
        state, 10, [&binner](double angle, std::uint32_t) { return binner.bin(angle); }, false);
  });
  // The latency-augmented state: angle bin crossed with the previous action.
  benchmark::RegisterBenchmark("BM_RawBin/270", [](benchmark::State& state) {
    const double* edges = seed_edges();
    time_binning(
        state, 270,
        [edges](double angle, std::uint32_t prev) { return raw_bin(angle, edges) * 27 + prev; },
        true);
  });
  benchmark::RegisterBenchmark("BM_LibraryBin/270", [](benchmark::State& state) {
    const qrecover::AngleAndPreviousActionState<qrecover::SeedBinner, 27> encoder(
        qrecover::seed_binner(), 27);
    time_binning(
        state, 270,
        [&encoder](double angle, std::uint32_t prev) {
          qrecover::Observation obs;
          obs.combined_angle = angle;
          obs.previous_action = prev;
          return encoder.encode(obs).state;
        },
        true);
  });
}

// ----------------------------------------------------------------------------- choices

template <class Choose>
void time_choices(benchmark::State& state, std::size_t states, std::size_t actions,
                  ExplorerKind kind, Choose& choose) {
  const std::vector<std::uint32_t> visit =
      make_indices(static_cast<std::uint32_t>(states), kSeed + 6);
  std::vector<std::uint64_t> hist(actions, 0);
  std::uint64_t t = 0;
  benchmark::DoNotOptimize(hist.data());
  for (auto _ : state) {
    ++hist[choose(visit[t & kStreamMask])];
    ++t;
    benchmark::ClobberMemory();
  }
  PlainTable ref = tied_table(states, actions);
  PlainRng rng(kSeed);
  std::vector<std::uint64_t> expected(actions, 0);
  for (std::uint64_t i = 0; i < t; ++i) {
    ++expected[reference_choose(kind, ref, visit[i & kStreamMask], rng)];
  }
  const std::uint64_t next_draw = rng.next();
  report_verified(state, hist == expected && choose.next_draw() == next_draw,
                  "choices differ from the reference replay");
  state.SetItemsProcessed(state.iterations());
}

template <int S, int A, ExplorerKind K>
struct RawChooser {
  std::unique_ptr<RawTable<S, A>> table = std::make_unique<RawTable<S, A>>();
  PlainRng rng{kSeed};
  double epsilon = plain_epsilon();

  RawChooser() {
    const PlainTable t = tied_table(S, A);
    for (std::size_t i = 0; i < t.q.size(); ++i) {
      table->q[i / A][i % A] = t.q[i];
      table->n[i / A][i % A] = t.n[i];
    }
  }
  std::size_t operator()(std::size_t s) {
    return raw_choose<A, K>(table->q[s], table->n[s], epsilon, rng);
  }
  std::uint64_t next_draw() { return rng.next(); }
};

template <class Table, class Explorer>
struct LibraryChooser {
  std::unique_ptr<Table> table;
  Explorer explorer{};
  qrecover::Rng rng{kSeed};

  LibraryChooser(std::size_t states, std::size_t actions)
      : table(std::make_unique<Table>(states, actions)) {
    copy_into(*table, tied_table(states, actions));
    explorer.begin_episode(kEpisode);
  }
  std::size_t operator()(std::size_t s) { return explorer.choose(*table, s, rng); }
  std::uint64_t next_draw() { return rng(); }
};

template <int S, int A, ExplorerKind K>
void register_choice() {
  const std::string suffix = "/" + size_name(S, A) + "/" + explorer_name(K);
  using Explorer = LibraryExplorer<K>;
  benchmark::RegisterBenchmark(("BM_RawChoice" + suffix).c_str(), [](benchmark::State& state) {
    RawChooser<S, A, K> chooser;
    time_choices(state, S, A, K, chooser);
  });
  benchmark::RegisterBenchmark(("BM_LibraryChoice" + suffix).c_str(), [](benchmark::State& state) {
    LibraryChooser<qrecover::QTable<S, A>, Explorer> chooser(S, A);
    time_choices(state, S, A, K, chooser);
  });
  if constexpr (K == ExplorerKind::greedy || K == ExplorerKind::least_visited) {
    benchmark::RegisterBenchmark(
        ("BM_LibraryChoice" + suffix + "/dynamic").c_str(), [](benchmark::State& state) {
          LibraryChooser<qrecover::QTable<Dynamic, Dynamic>, Explorer> chooser(S, A);
          time_choices(state, S, A, K, chooser);
        });
  }
}

template <int S, int A>
void register_choices() {
  register_choice<S, A, ExplorerKind::uniform>();
  register_choice<S, A, ExplorerKind::least_visited>();
  register_choice<S, A, ExplorerKind::epsilon_greedy>();
  register_choice<S, A, ExplorerKind::greedy>();
}

// ----------------------------------------------------------------------------- max over a row

template <class MaxOf>
void time_max(benchmark::State& state, std::size_t states, std::size_t actions, MaxOf max_of) {
  const std::vector<std::uint32_t> visit =
      make_indices(static_cast<std::uint32_t>(states), kSeed + 7);
  double sum = 0.0;
  std::uint64_t t = 0;
  benchmark::DoNotOptimize(&sum);
  for (auto _ : state) {
    sum += max_of(visit[t & kStreamMask]);
    ++t;
    benchmark::ClobberMemory();
  }
  PlainTable ref = tied_table(states, actions);
  double expected = 0.0;
  for (std::uint64_t i = 0; i < t; ++i) {
    expected += reference_max(ref, visit[i & kStreamMask]);
  }
  report_verified(state, sum == expected, "sum of maxima differs from the reference replay");
  state.SetItemsProcessed(state.iterations());
}

template <int S, int A>
void register_max() {
  const std::string suffix = "/" + size_name(S, A);
  benchmark::RegisterBenchmark(("BM_RawMax" + suffix).c_str(), [](benchmark::State& state) {
    RawChooser<S, A, ExplorerKind::greedy> raw;  // only its table is used
    time_max(state, S, A, [&raw](std::size_t s) { return raw_max(raw.table->q[s]); });
  });
  benchmark::RegisterBenchmark(("BM_LibraryMax" + suffix).c_str(), [](benchmark::State& state) {
    LibraryChooser<qrecover::QTable<S, A>, qrecover::GreedyExplorer> lib(S, A);
    time_max(state, S, A, [&lib](std::size_t s) { return lib.table->max_value(s); });
  });
  benchmark::RegisterBenchmark(
      ("BM_LibraryMax" + suffix + "/dynamic").c_str(), [](benchmark::State& state) {
        LibraryChooser<qrecover::QTable<Dynamic, Dynamic>, qrecover::GreedyExplorer> lib(S, A);
        time_max(state, S, A, [&lib](std::size_t s) { return lib.table->max_value(s); });
      });
}

// ----------------------------------------------------------------------------- updates

template <class Update, class Matches>
void time_updates(benchmark::State& state, std::size_t states, std::size_t actions, Update update,
                  Matches matches) {
  const std::vector<PlainTransition> transitions = make_transitions(states, actions);
  std::uint64_t t = 0;
  for (auto _ : state) {
    update(transitions[t & kStreamMask]);
    ++t;
    benchmark::ClobberMemory();
  }
  PlainTable ref(states, actions);
  for (std::uint64_t i = 0; i < t; ++i) {
    const PlainTransition& tr = transitions[i & kStreamMask];
    reference_update(ref, tr.state, tr.action, tr.reward, tr.next);
  }
  report_verified(state, matches(ref), "table differs from the reference replay");
  state.SetItemsProcessed(state.iterations());
}

template <class Table>
void time_library_updates(benchmark::State& state, std::size_t states, std::size_t actions) {
  auto table = std::make_unique<Table>(states, actions);
  benchmark::DoNotOptimize(table.get());
  const qrecover::QLearner<qrecover::VisitCountRate> learner(qrecover::QLearningParams{kGamma});
  time_updates(
      state, states, actions,
      [&](const PlainTransition& tr) {
        learner.update(*table, qrecover::Transition{tr.state, tr.action, tr.reward, tr.next, false},
                       kEpisode);
      },
      [&](const PlainTable& ref) { return table_matches(*table, ref); });
}

template <int S, int A>
void register_updates() {
  const std::string suffix = "/" + size_name(S, A);
  benchmark::RegisterBenchmark(("BM_RawUpdate" + suffix).c_str(), [](benchmark::State& state) {
    auto table = std::make_unique<RawTable<S, A>>();
    benchmark::DoNotOptimize(table.get());
    time_updates(
        state, S, A,
        [&](const PlainTransition& tr) { table->update(tr.state, tr.action, tr.reward, tr.next); },
        [&](const PlainTable& ref) { return table->matches(ref); });
  });
  benchmark::RegisterBenchmark(("BM_LibraryUpdate" + suffix).c_str(), [](benchmark::State& state) {
    time_library_updates<qrecover::QTable<S, A>>(state, S, A);
  });
  benchmark::RegisterBenchmark(
      ("BM_LibraryUpdate" + suffix + "/dynamic").c_str(), [](benchmark::State& state) {
        time_library_updates<qrecover::QTable<Dynamic, Dynamic>>(state, S, A);
      });
}

}  // namespace

void register_component_benchmarks() {
  register_binning();
  register_choices<10, 9>();
  register_choices<270, 27>();
  register_max<10, 9>();
  register_max<270, 27>();
  register_updates<10, 9>();
  register_updates<270, 27>();
}

}  // namespace qrbench
