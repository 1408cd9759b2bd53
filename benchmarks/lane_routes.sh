#!/usr/bin/env bash
# Whether the 10 cm lane holds on the named routes (issue 20, "the routes' corners stay within the
# lane too"): best with --lane-half-width-m 0.1 on each route, the ideal robot with 0.2 s latency
# and the realistic Magni, biases -20..20 deg/s, up to 3 training laps with a greedy lap after
# each (benchmarks/routes.sh's protocol). One Markdown row per cell: the largest |cross-track| over
# every control period of the run, of the reported pose and of the true one (mm,
# median/p90/max over the seeds).
#
#   [ROUTES="square ..."] [THREADS=N] benchmarks/lane_routes.sh BUILD_DIR [SEEDS]
set -euo pipefail

source "$(dirname "$0")/sim_env.sh" "$@"

echo "| route | robot | bias (deg/s) | learned in 3 laps | mean laps | forgot | reported (mm) | true (mm) |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
for route in $routes; do
  for robot in ideal realistic; do
    robot_flags "$robot" --latency-s 0.2
    for bias in -20 -5 8 20; do
      "$sim" experiment --config best --seeds "$seeds" --max-episodes 3 --eval-every 1 --seed 1 \
        --bias-deg-s "$bias" --route "$route" --lane-half-width-m 0.1 "${extra[@]}" --no-pi \
        ${THREADS:+--threads "$THREADS"} --json |
        "$python" -c "
import json, sys
c = json.load(sys.stdin)['configs'][0]
mm = lambda d: '/'.join(f'{1000 * d[k]:.0f}' for k in ('median', 'p90', 'max'))
mean = c['episodes_to_learn']['mean']
print(f\"| $route | $robot | $bias | {100 * c['learned_fraction']:.1f} % | \"
      f\"{'-' if mean is None else f'{mean:.2f}'} | {100 * (c['forgot_fraction'] or 0):.1f} % \"
      f\"| {mm(c['max_cross_track_m'])} | {mm(c['true_max_cross_track_m'])} |\")"
    done
  done
done
