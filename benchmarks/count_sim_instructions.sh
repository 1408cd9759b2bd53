#!/usr/bin/env bash
# Instructions per simulator step of the experiment runner, end to end (trainer, simulated robot,
# path projection, learning, evaluation episodes, the session protocol), counted by valgrind's
# callgrind over the whole `qrecover-sim experiment` process on one thread, divided by the
# "steps" its JSON reports.
#
# Two numbers per configuration:
#   - per step, whole process: all instructions of a run of SMALL seeds / its steps (start-up,
#     option parsing and the JSON output included);
#   - per step, marginal: (instructions at LARGE seeds - at SMALL seeds) / (steps at LARGE -
#     steps at SMALL), so that the fixed costs drop out.
#
#   benchmarks/count_sim_instructions.sh [BUILD_DIR] [SMALL] [LARGE]
#       default build-bench (as run.sh), 20 and 200 seeds
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-${QRECOVER_BENCH_BUILD_DIR:-$root/build-bench}}"
small="${2:-20}"
large="${3:-200}"
sim="$build/examples/simulator/cli/qrecover-sim"
command -v valgrind >/dev/null || { echo "count_sim_instructions.sh: needs valgrind" >&2; exit 1; }
[ -x "$sim" ] || { echo "count_sim_instructions.sh: build $sim first (target qrecover-sim)" >&2; exit 1; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

count() {  # SEEDS ARGS... -> "instructions steps"
  local seeds="$1"
  shift
  valgrind --tool=callgrind --callgrind-out-file=/dev/null \
    "$sim" experiment --seeds "$seeds" --threads 1 --no-pi --json "$@" \
    >"$tmp/out.json" 2>"$tmp/err.txt"
  local ir steps
  ir="$(sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$tmp/err.txt")"
  steps="$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["steps"])' "$tmp/out.json")"
  echo "$ir $steps"
}

run() {  # LABEL ARGS...
  local label="$1"
  shift
  read -r ir_s steps_s < <(count "$small" "$@")
  read -r ir_l steps_l < <(count "$large" "$@")
  python3 -c "
s, l = $ir_s, $ir_l
ns, nl = $steps_s, $steps_l
print(f'$label: $small seeds {s} instructions / {ns} steps = {s / ns:.1f} per step; '
      f'marginal ($small -> $large seeds) {(l - s) / (nl - ns):.1f} per step')"
}

run "basic" --config basic
run "optimized" --config optimized
run "optimized --explorer epsilon-greedy" --config optimized --explorer epsilon-greedy
