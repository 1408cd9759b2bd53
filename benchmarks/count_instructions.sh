#!/usr/bin/env bash
# Instructions per learning step (10x9 seed step), hand-written and through qrecover, counted by
# valgrind's callgrind: the loop runs 100,000 and 200,000 steps and the difference is divided by
# 100,000, so set-up and the reference replay drop out.
#
#   benchmarks/count_instructions.sh [BUILD_DIR]     # default build-bench, as run.sh
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-${QRECOVER_BENCH_BUILD_DIR:-$root/build-bench}}"
loop="$build/benchmarks/qrecover-step-loop"
command -v valgrind >/dev/null || { echo "count_instructions.sh: needs valgrind" >&2; exit 1; }
[ -x "$loop" ] || { echo "count_instructions.sh: build $loop first (target qrecover-step-loop)" >&2; exit 1; }

collected() {  # instructions callgrind collected inside run_steps
  valgrind --tool=callgrind --callgrind-out-file=/dev/null --toggle-collect='*run_steps*' \
    "$loop" "$@" 2>&1 | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}

for explorer in uniform least_visited epsilon_greedy; do
  for kind in raw library; do
    small="$(collected "$kind" "$explorer" 100000)"
    large="$(collected "$kind" "$explorer" 200000)"
    python3 -c "print(f'$kind $explorer: {($large - $small) / 100000:.1f} instructions per step')"
  done
done
