// qrecover-step-loop: runs N full learning steps of one step benchmark outside Google Benchmark,
// so that valgrind's callgrind can count the instructions of a step exactly (the time of a step
// on this shared machine is noisy; its instruction count is not). See count_instructions.sh.
//
//   qrecover-step-loop raw|library uniform|least_visited|epsilon_greedy STEPS
#include "plain.hpp"
#include "reference.hpp"
#include "steppers.hpp"

#include <qrecover/qrecover.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

namespace {

using namespace qrbench;

// Not inlined, so that callgrind can collect exactly this loop (--toggle-collect=*run_steps*).
template <class Stepper>
__attribute__((noinline)) void run_steps(Stepper& stepper, long steps) {
  for (long i = 0; i < steps; ++i) {
    stepper.step();
    asm volatile("" ::: "memory");  // what benchmark::ClobberMemory() does in the benchmarks
  }
}

template <class Stepper>
int run_and_verify(Stepper& stepper, long steps, const StepSpec& spec) {
  run_steps(stepper, steps);
  StepOutcome ref = reference_steps(spec, static_cast<std::uint64_t>(steps));
  if (!stepper.matches(ref)) {
    std::fprintf(stderr, "qrecover-step-loop: table differs from the reference replay\n");
    return 1;
  }
  return 0;
}

template <ExplorerKind K, class Explorer>
int run(bool raw, long steps) {
  const StepSpec spec{9, false, K};
  if (raw) {
    auto stepper = std::make_unique<RawStepper<9, false, K>>();
    return run_and_verify(*stepper, steps, spec);
  }
  using Encoder = qrecover::AngleState<qrecover::SeedBinner>;
  using Stepper = LibraryStepper<Encoder, qrecover::SeedActionSet, Explorer, qrecover::SeedQTable>;
  auto stepper = std::make_unique<Stepper>(
      Encoder(), qrecover::SeedActionSet::from_angular_deg(turn_rates_deg(9), 0.2));
  return run_and_verify(*stepper, steps, spec);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string kind = argc == 4 ? argv[1] : "";
  const std::string explorer = argc == 4 ? argv[2] : "";
  const long steps = argc == 4 ? std::atol(argv[3]) : 0;
  if ((kind != "raw" && kind != "library") || steps <= 0) {
    std::fprintf(stderr,
                 "usage: qrecover-step-loop raw|library uniform|least_visited|epsilon_greedy "
                 "STEPS (10x9 seed step)\n");
    return 2;
  }
  const bool raw = kind == "raw";
  if (explorer == "uniform") {
    return run<ExplorerKind::uniform, qrecover::UniformRandomExplorer>(raw, steps);
  }
  if (explorer == "least_visited") {
    return run<ExplorerKind::least_visited, qrecover::LeastVisitedExplorer>(raw, steps);
  }
  if (explorer == "epsilon_greedy") {
    return run<ExplorerKind::epsilon_greedy, qrecover::EpsilonGreedyExplorer>(raw, steps);
  }
  std::fprintf(stderr, "qrecover-step-loop: unknown explorer '%s'\n", explorer.c_str());
  return 2;
}
