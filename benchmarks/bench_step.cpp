// BM_RawStep/<S>x<A>/<explorer> and BM_LibraryStep/<S>x<A>/<explorer>[/dynamic]: one full
// learning step (choice, toy environment, binning, reward, Bellman update with the max over
// the next state), timed per step.
#include "plain.hpp"
#include "reference.hpp"
#include "registry.hpp"
#include "steppers.hpp"

#include <qrecover/qrecover.hpp>

#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

namespace qrbench {
namespace {

template <class Stepper>
void time_steps(benchmark::State& state, Stepper& stepper, const StepSpec& spec) {
  benchmark::DoNotOptimize(&stepper);  // the stepper escapes: its stores must happen
  for (auto _ : state) {
    stepper.step();
    benchmark::ClobberMemory();
  }
  StepOutcome ref = reference_steps(spec, static_cast<std::uint64_t>(state.iterations()));
  report_verified(state, stepper.matches(ref), "table differs from the reference replay");
  state.SetItemsProcessed(state.iterations());
}

// The seed's binner for 10 bins, otherwise the same evenly spread edges as the hand-written code.
template <int Bins>
qrecover::EdgeBinner<Bins> fixed_binner() {
  if constexpr (Bins == kAngleBins) {
    return qrecover::seed_binner();
  } else {
    return qrecover::EdgeBinner<Bins>(angle_edges_rad(Bins));
  }
}

template <int Bins>
qrecover::EdgeBinner<qrecover::Dynamic> dynamic_binner() {
  const auto edges = fixed_binner<Bins>().edges();
  return qrecover::EdgeBinner<qrecover::Dynamic>(std::vector<double>(edges.begin(), edges.end()));
}

template <int A>
qrecover::ActionSet<A> actions_of(std::size_t count) {
  return qrecover::ActionSet<A>::from_angular_deg(turn_rates_deg(count), 0.2);
}

std::string size_name(const StepSpec& spec) {
  return std::to_string(spec.states()) + "x" + std::to_string(spec.actions);
}

template <int A, bool Latency, int Bins, ExplorerKind K>
void register_fixed_library(const StepSpec& spec, const std::string& suffix) {
  using Explorer = LibraryExplorer<K>;
  benchmark::RegisterBenchmark(
      ("BM_LibraryStep" + suffix).c_str(), [spec](benchmark::State& state) {
        using Binner = qrecover::EdgeBinner<Bins>;
        if constexpr (Latency) {
          using Encoder = qrecover::AngleAndPreviousActionState<Binner, A>;
          using Stepper = LibraryStepper<Encoder, qrecover::ActionSet<A>, Explorer,
                                         qrecover::QTable<Encoder::static_states, A>>;
          auto stepper =
              std::make_unique<Stepper>(Encoder(fixed_binner<Bins>(), A), actions_of<A>(A));
          time_steps(state, *stepper, spec);
        } else {
          using Encoder = qrecover::AngleState<Binner>;
          using Stepper = LibraryStepper<Encoder, qrecover::ActionSet<A>, Explorer,
                                         qrecover::QTable<Encoder::static_states, A>>;
          auto stepper = std::make_unique<Stepper>(Encoder(fixed_binner<Bins>()), actions_of<A>(A));
          time_steps(state, *stepper, spec);
        }
      });
}

template <int A, bool Latency, int Bins, ExplorerKind K>
void register_size_and_explorer() {
  const StepSpec spec{static_cast<std::size_t>(A), Latency, K, static_cast<std::size_t>(Bins)};
  const std::string suffix = "/" + size_name(spec) + "/" + explorer_name(K);
  using Explorer = LibraryExplorer<K>;
  using qrecover::Dynamic;

  benchmark::RegisterBenchmark(("BM_RawStep" + suffix).c_str(), [spec](benchmark::State& state) {
    auto stepper = std::make_unique<RawStepper<A, Latency, K, Bins>>();
    time_steps(state, *stepper, spec);
  });

  // Eigen keeps fixed-size matrices inline and refuses those over 128 KB: a large table is
  // sized at run time only, as the experiment runner sizes every table.
  constexpr bool fixed_fits = (Latency ? Bins * A : Bins) * A * 8 <= 128 * 1024;
  if constexpr (fixed_fits) {
    register_fixed_library<A, Latency, Bins, K>(spec, suffix);
  }

  // Everything sized at run time: dynamic Eigen table, edge vector, command vector.
  benchmark::RegisterBenchmark(
      ("BM_LibraryStep" + suffix + "/dynamic").c_str(), [spec](benchmark::State& state) {
        using Table = qrecover::QTable<Dynamic, Dynamic>;
        using Actions = qrecover::ActionSet<Dynamic>;
        if constexpr (Latency) {
          using Encoder =
              qrecover::AngleAndPreviousActionState<qrecover::EdgeBinner<Dynamic>, Dynamic>;
          using Stepper = LibraryStepper<Encoder, Actions, Explorer, Table>;
          auto stepper =
              std::make_unique<Stepper>(Encoder(dynamic_binner<Bins>(), A), actions_of<Dynamic>(A));
          time_steps(state, *stepper, spec);
        } else {
          using Encoder = qrecover::AngleState<qrecover::EdgeBinner<Dynamic>>;
          using Stepper = LibraryStepper<Encoder, Actions, Explorer, Table>;
          auto stepper =
              std::make_unique<Stepper>(Encoder(dynamic_binner<Bins>()), actions_of<Dynamic>(A));
          time_steps(state, *stepper, spec);
        }
      });
}

template <int A, bool Latency, int Bins = kAngleBins>
void register_size() {
  register_size_and_explorer<A, Latency, Bins, ExplorerKind::uniform>();
  register_size_and_explorer<A, Latency, Bins, ExplorerKind::least_visited>();
  register_size_and_explorer<A, Latency, Bins, ExplorerKind::epsilon_greedy>();
}

}  // namespace

void register_step_benchmarks() {
  register_size<9, false>();  // the seed: 10 angle bins x 9 turn rates
  register_size<27, true>();  // latency-augmented: (10 angle bins x 27 previous actions) x 27
  // A large latency-augmented state: (40 angle bins of 1.25 deg x 25 previous actions) x 25,
  // 400 KB of values and counts, too large for Eigen's fixed sizes (sized at run time only).
  register_size<25, true, 40>();
}

}  // namespace qrbench
