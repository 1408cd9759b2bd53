#!/usr/bin/env bash
# best over the damage range of docs/results.md: latency 0-0.2 s x bias -20..20 deg/s x right motor
# ratio 0.8-1.0, on an ideal robot and with the realistic Magni's limits and noise; 1000 seeds
# each, up to 10 training episodes, a greedy evaluation after each. One line per cell:
#   env latency_s bias_deg_s motor_ratio learned forgot mean_episodes p90 rms_m pi_rms_m
#
#   benchmarks/damage_range.sh BUILD_DIR [SEEDS] [-- extra qrecover-sim experiment flags]
set -euo pipefail

[ $# -ge 1 ] || { echo "usage: $0 BUILD_DIR [SEEDS] [-- FLAGS...]" >&2; exit 2; }
sim="$1/examples/simulator/cli/qrecover-sim"
shift
seeds=1000
if [ $# -gt 0 ] && [ "$1" != "--" ]; then
  seeds="$1"
  shift
fi
[ $# -gt 0 ] && [ "$1" = "--" ] && shift
[ -x "$sim" ] || { echo "error: $sim not found (cmake --build BUILD_DIR --target qrecover-sim)" >&2; exit 1; }

realistic=(--magni-limits --turn-noise-deg-s 3 --pose-noise-m 0.005)
echo "env latency_s bias_deg_s motor_ratio learned forgot mean_episodes p90 rms_m pi_rms_m"
for latency in 0 0.05 0.1 0.15 0.2; do
  for bias in -20 -10 -5 5 10 20; do
    for ratio in 0.8 0.9 1.0; do
      for env in ideal realistic; do
        extra=()
        [ "$env" = realistic ] && extra=("${realistic[@]}")
        "$sim" experiment --config best --seeds "$seeds" --max-episodes 10 --eval-every 1 --seed 1 \
          --latency-s "$latency" --bias-deg-s "$bias" --motor-ratio "$ratio" "${extra[@]}" "$@" \
          --json | /usr/bin/python3 -c "
import json, sys
j = json.load(sys.stdin)
c, pi = j['configs'][0], j['pi_baseline']
e = c['episodes_to_learn']
print('$env', $latency, $bias, $ratio, c['learned_fraction'], c['forgot_fraction'], e['mean'],
      e['p90'], c['final_rms_cross_track_m']['median'], pi['final_rms_cross_track_m']['median'])"
      done
    done
  done
done
