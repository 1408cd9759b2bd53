// qrecover-benchmarks: the learning step and its parts, hand-written versus through qrecover.
#include "registry.hpp"

#include <benchmark/benchmark.h>

int main(int argc, char** argv) {
  qrbench::register_step_benchmarks();
  qrbench::register_component_benchmarks();
  qrbench::register_simulator_benchmarks();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) {
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
