#!/usr/bin/env bash
# Experiment-runner throughput of two builds, alternated (A B A B ...) so that both see the same
# machine load, with `uptime` before each run. Writes OUT_DIR/{a,b}-N.json (the runner's JSON),
# OUT_DIR/uptime.txt, and prints the median and range of steps per second (wall and CPU) of each.
#
#   benchmarks/ab_experiment.sh BUILD_A BUILD_B OUT_DIR [PAIRS] [-- qrecover-sim experiment args]
#       default 5 pairs; default arguments: --seeds 1000 --threads 2 --no-pi --json
set -euo pipefail

[ $# -ge 3 ] || { echo "usage: $0 BUILD_A BUILD_B OUT_DIR [PAIRS] [-- ARGS...]" >&2; exit 2; }
build_a="$1"
build_b="$2"
out="$3"
shift 3
pairs=5
if [ $# -gt 0 ] && [ "$1" != "--" ]; then
  pairs="$1"
  shift
fi
[ $# -gt 0 ] && [ "$1" = "--" ] && shift
args=("$@")
[ ${#args[@]} -gt 0 ] || args=(--seeds 1000 --threads 2 --no-pi --json)

mkdir -p "$out"
: >"$out/uptime.txt"
for i in $(seq 1 "$pairs"); do
  for side in a b; do
    build="$build_a"
    [ "$side" = b ] && build="$build_b"
    echo "$side-$i: $(uptime)" >>"$out/uptime.txt"
    "$build/examples/simulator/cli/qrecover-sim" experiment "${args[@]}" >"$out/$side-$i.json"
  done
done
echo "end: $(uptime)" >>"$out/uptime.txt"

python3 - "$out" "$pairs" <<'EOF'
import json, statistics, sys
out, pairs = sys.argv[1], int(sys.argv[2])
for side in "ab":
    runs = [json.load(open(f"{out}/{side}-{i}.json")) for i in range(1, pairs + 1)]
    for key in ("steps_per_cpu_second", "steps_per_second"):
        v = [r[key] / 1e6 for r in runs]
        print(f"{side} {key}: median {statistics.median(v):.2f} M, min {min(v):.2f}, "
              f"max {max(v):.2f} ({' '.join(f'{x:.2f}' for x in v)})")
    print(f"{side} steps: {sorted(set(r['steps'] for r in runs))}")
EOF
