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

template <ExplorerKind K>
struct LibraryExplorer;
template <>
struct LibraryExplorer<ExplorerKind::uniform> {
  using type = qrecover::UniformRandomExplorer;
};
template <>
struct LibraryExplorer<ExplorerKind::least_visited> {
  using type = qrecover::LeastVisitedExplorer;
};
template <>
struct LibraryExplorer<ExplorerKind::epsilon_greedy> {
  using type = qrecover::EpsilonGreedyExplorer;
};

qrecover::EdgeBinner<qrecover::Dynamic> dynamic_seed_binner() {
  const auto edges = qrecover::seed_binner().edges();
  return qrecover::EdgeBinner<qrecover::Dynamic>(std::vector<double>(edges.begin(), edges.end()));
}

template <int A>
qrecover::ActionSet<A> actions_of(std::size_t count) {
  return qrecover::ActionSet<A>::from_angular_deg(turn_rates_deg(count), 0.2);
}

std::string size_name(const StepSpec& spec) {
  return std::to_string(spec.states()) + "x" + std::to_string(spec.actions);
}

template <int A, bool Latency, ExplorerKind K>
void register_size_and_explorer() {
  const StepSpec spec{static_cast<std::size_t>(A), Latency, K};
  const std::string suffix = "/" + size_name(spec) + "/" + explorer_name(K);
  using Explorer = typename LibraryExplorer<K>::type;
  using qrecover::Dynamic;

  benchmark::RegisterBenchmark(("BM_RawStep" + suffix).c_str(), [spec](benchmark::State& state) {
    auto stepper = std::make_unique<RawStepper<A, Latency, K>>();
    time_steps(state, *stepper, spec);
  });

  benchmark::RegisterBenchmark(
      ("BM_LibraryStep" + suffix).c_str(), [spec](benchmark::State& state) {
        if constexpr (Latency) {
          using Encoder = qrecover::AngleAndPreviousActionState<qrecover::SeedBinner, A>;
          using Stepper = LibraryStepper<Encoder, qrecover::ActionSet<A>, Explorer,
                                         qrecover::QTable<Encoder::static_states, A>>;
          auto stepper =
              std::make_unique<Stepper>(Encoder(qrecover::seed_binner(), A), actions_of<A>(A));
          time_steps(state, *stepper, spec);
        } else {
          using Encoder = qrecover::AngleState<qrecover::SeedBinner>;
          using Stepper = LibraryStepper<Encoder, qrecover::ActionSet<A>, Explorer,
                                         qrecover::QTable<Encoder::static_states, A>>;
          auto stepper = std::make_unique<Stepper>(Encoder(), actions_of<A>(A));
          time_steps(state, *stepper, spec);
        }
      });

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
              std::make_unique<Stepper>(Encoder(dynamic_seed_binner(), A), actions_of<Dynamic>(A));
          time_steps(state, *stepper, spec);
        } else {
          using Encoder = qrecover::AngleState<qrecover::EdgeBinner<Dynamic>>;
          using Stepper = LibraryStepper<Encoder, Actions, Explorer, Table>;
          auto stepper =
              std::make_unique<Stepper>(Encoder(dynamic_seed_binner()), actions_of<Dynamic>(A));
          time_steps(state, *stepper, spec);
        }
      });
}

template <int A, bool Latency>
void register_size() {
  register_size_and_explorer<A, Latency, ExplorerKind::uniform>();
  register_size_and_explorer<A, Latency, ExplorerKind::least_visited>();
  register_size_and_explorer<A, Latency, ExplorerKind::epsilon_greedy>();
}

}  // namespace

void register_step_benchmarks() {
  register_size<9, false>();  // the seed: 10 angle bins x 9 turn rates
  register_size<27, true>();  // latency-augmented: (10 angle bins x 27 previous actions) x 27
}

}  // namespace qrbench
