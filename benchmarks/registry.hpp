// Each benchmark file registers its benchmarks with explicit names, so that every library
// benchmark pairs with its hand-written baseline by name (BM_Library... <-> BM_Raw...).
#pragma once

#include <benchmark/benchmark.h>

#include <string>
#include <utility>

namespace qrbench {

void register_step_benchmarks();
void register_component_benchmarks();
void register_simulator_benchmarks();

/// Records that the benchmark's result matched its reference replay, or fails it.
inline void report_verified(benchmark::State& state, bool matched, const char* what) {
  if (matched) {
    state.counters["verified"] = 1;
  } else {
    state.SkipWithError(what);
  }
}

}  // namespace qrbench
