#!/usr/bin/env bash
# One command for docs/performance.md: builds qrecover-benchmarks and qrecover-sim in Release,
# runs every benchmark 5 times (medians), runs the experiment runner, writes both JSON files and
# the machine's load (uptime before and after) to benchmarks/results/ and regenerates the
# results section of docs/performance.md.
#
#   benchmarks/run.sh                  # build dir: build-bench (QRECOVER_BENCH_BUILD_DIR)
#   benchmarks/run.sh --benchmark_filter=Step   # extra flags go to qrecover-benchmarks
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${QRECOVER_BENCH_BUILD_DIR:-$root/build-bench}"
results="$root/benchmarks/results"
jobs="${QRECOVER_BENCH_JOBS:-2}"

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DQRECOVER_WERROR=ON \
  -DQRECOVER_BUILD_TESTS=OFF -DQRECOVER_BUILD_EXAMPLES=ON -DQRECOVER_BUILD_ROS=OFF \
  -DQRECOVER_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$build" -j "$jobs" --target qrecover-benchmarks qrecover-sim qrecover-step-loop

mkdir -p "$results"
# Written next to the final files first, so an interrupted run leaves the old results whole.
bench_tmp="$(mktemp "$results/.benchmarks.json.XXXXXX")"
exp_tmp="$(mktemp "$results/.experiment.json.XXXXXX")"
uptime_tmp="$(mktemp "$results/.uptime.txt.XXXXXX")"
trap 'rm -f "$bench_tmp" "$exp_tmp" "$uptime_tmp"' EXIT

# How busy the shared machine was, before and after: the docs show it next to the numbers.
echo "before: $(uptime)" >"$uptime_tmp"

"$build/benchmarks/qrecover-benchmarks" \
  --benchmark_repetitions=5 --benchmark_min_time=0.25 \
  --benchmark_display_aggregates_only=true \
  --benchmark_out="$bench_tmp" --benchmark_out_format=json "$@"

# The experiment runner: both seed configurations, 1000 seeds each, on every core.
"$build/examples/simulator/cli/qrecover-sim" experiment --seeds 1000 --no-pi --json >"$exp_tmp"

echo "after: $(uptime)" >>"$uptime_tmp"

chmod 644 "$bench_tmp" "$exp_tmp" "$uptime_tmp"
mv "$bench_tmp" "$results/benchmarks.json"
mv "$exp_tmp" "$results/experiment.json"
mv "$uptime_tmp" "$results/uptime.txt"
python3 "$root/benchmarks/report.py" "$results/benchmarks.json" "$results/experiment.json" \
  "$build" "$root/docs/performance.md"
