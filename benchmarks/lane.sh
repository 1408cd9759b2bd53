#!/usr/bin/env bash
# How far best takes the robot off the line while it learns, with and without a lane (issue 20):
# biases -20..20 deg/s on the ideal robot and the realistic Magni (latency 0.2 s, limits, noise,
# right motor 0.9); 1000 seeds each, up to 10 training episodes, a greedy evaluation after each.
# The lanes: none (best before issue 20), best's default (5 cm, refusals learnt), the same with
# refusals not learnt (the ablation), and 10 cm (refusals learnt).
# One Markdown row per cell, distances in mm (median/p90/max over the seeds):
#   robot | lane | bias | learned | mean episodes | forgot | first training episode | every episode | PI's run
#
#   benchmarks/lane.sh BUILD_DIR [SEEDS]
set -euo pipefail

source "$(dirname "$0")/sim_env.sh" "$@"

echo "| robot | lane | bias (deg/s) | learned | mean episodes | forgot | first training episode (mm) | every episode (mm) | PI's run (mm) |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for robot in ideal realistic; do
  robot_flags "$robot"
  for lane in none default no-refusals 10cm; do
    case "$lane" in
      none) flags=(--lane-half-width-m 0) ;;
      default) flags=() ;;
      no-refusals) flags=(--lane-learn-refusals false) ;;
      10cm) flags=(--lane-half-width-m 0.1) ;;
    esac
    for bias in -20 -13 -5 8 17 20; do
      "$sim" experiment --config best --seeds "$seeds" --max-episodes 10 --eval-every 1 --seed 1 \
        --bias-deg-s "$bias" "${flags[@]}" "${extra[@]}" --json |
        "$python" -c "
import json, sys
j = json.load(sys.stdin)
c, pi = j['configs'][0], j['pi_baseline']
mm = lambda d: '/'.join(f'{1000 * d[k]:.0f}' for k in ('median', 'p90', 'max'))
print(f\"| $robot | $lane | $bias | {100 * c['learned_fraction']:.1f} % | {c['episodes_to_learn']['mean']:.2f} \"
      f\"| {100 * (c['forgot_fraction'] or 0):.1f} % | {mm(c['first_training_max_cross_track_m'])} \"
      f\"| {mm(c['max_cross_track_m'])} | {mm(pi['first_training_max_cross_track_m'])} |\")"
    done
  done
done
