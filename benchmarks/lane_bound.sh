#!/usr/bin/env bash
# Whether a lane is a hard bound (issue 20): best in a 10 cm lane, biases -20..20 deg/s, on the
# ideal robot with 0.2 s latency and on the realistic Magni (latency 0.2 s, limits, noise, right
# motor 0.9), with and without the shuttle's turns; 1000 seeds each, up to 10 training episodes,
# a greedy evaluation after each. One Markdown row per cell: the largest |cross-track| over every
# step of the run, of the reported pose and of the true one (mm, median/p90/max over the seeds).
#
#   benchmarks/lane_bound.sh BUILD_DIR [SEEDS]
set -euo pipefail

source "$(dirname "$0")/sim_env.sh" "$@"

echo "| robot | shuttle | bias (deg/s) | mean episodes | forgot | reported (mm) | true (mm) |"
echo "| --- | --- | --- | --- | --- | --- | --- |"
for robot in ideal realistic; do
  robot_flags "$robot" --latency-s 0.2
  for shuttle in no yes; do
    legs=()
    [ "$shuttle" = yes ] && legs=(--shuttle)
    for bias in -20 -13 -5 8 17 20; do
      "$sim" experiment --config best --seeds "$seeds" --max-episodes 10 --eval-every 1 --seed 1 \
        --bias-deg-s "$bias" --lane-half-width-m 0.1 "${extra[@]}" "${legs[@]}" --no-pi --json |
        "$python" -c "
import json, sys
c = json.load(sys.stdin)['configs'][0]
mm = lambda d: '/'.join(f'{1000 * d[k]:.0f}' for k in ('median', 'p90', 'max'))
print(f\"| $robot | $shuttle | $bias | {c['episodes_to_learn']['mean']:.2f} | {100 * (c['forgot_fraction'] or 0):.1f} % \"
      f\"| {mm(c['max_cross_track_m'])} | {mm(c['true_max_cross_track_m'])} |\")"
    done
  done
done
