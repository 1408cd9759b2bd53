#!/usr/bin/env bash
# Issue 21's must-show in the simulator: best on the named routes (bias -10 deg/s, the ideal
# robot and the realistic Magni), up to 3 training laps with a greedy lap after each; the same
# at 0.35 m/s; and the transfer of a table learned on the line to the rounded square's first lap.
# One Markdown row per cell; distances in mm (median/p90/max over the seeds where three):
#   route | robot | speed | learned in 3 laps | mean laps | forgot | RMS | PI RMS | RMS / PI |
#   away from corners | corner position | corner heading (deg)
# The transfer: seeds whose first rounded-square lap, driven greedily with the line's table
# (10 training episodes on the line), passes (TRANSFER_SEEDS of them, 100 unless given: one
# process per seed).
#
#   [ROUTES="square ..."] benchmarks/routes.sh BUILD_DIR [SEEDS]   (ROUTES: the routes' rows to run)
set -euo pipefail

source "$(dirname "$0")/sim_env.sh" "$@"

echo "| route | robot | speed (m/s) | learned in 3 laps | mean laps | forgot | RMS (mm) | PI RMS (mm) | RMS / PI | away from corners (mm) | corner position (mm) | corner heading (deg) |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for route in $routes; do
  for robot in ideal realistic; do
    robot_flags "$robot"
    for speed in 0.2 0.35; do
      "$sim" experiment --config best --seeds "$seeds" --max-episodes 3 --eval-every 1 --seed 1 \
        --bias-deg-s -10 --route "$route" --speed "$speed" "${extra[@]}" --json |
        "$python" -c "
import json, sys
j = json.load(sys.stdin)
b, pi = j['configs'][0], j['pi_baseline']
r = b['route']
mm = lambda d: '/'.join(f'{1000 * d[k]:.1f}' for k in ('median', 'p90', 'max'))
deg = lambda d: '/'.join(f'{d[k]:.2f}' for k in ('median', 'p90', 'max'))
rms, pirms = b['final_rms_cross_track_m']['median'], pi['final_rms_cross_track_m']['median']
mean = b['episodes_to_learn']['mean']
print(f\"| $route | $robot | $speed | {100 * b['learned_fraction']:.1f} % | \"
      f\"{'-' if mean is None else f'{mean:.2f}'} | {100 * (b['forgot_fraction'] or 0):.1f} % | \"
      f'{1000 * rms:.2f} | {1000 * pirms:.2f} | {rms / pirms:.2f} | '
      f\"{mm(r['away_from_corners_max_cross_track_m'])} | {mm(r['corner_position_error_m'])} | \"
      f\"{deg(r['corner_heading_error_deg'])} |\")
"
    done
  done
done

transfer_seeds="${TRANSFER_SEEDS:-100}"
echo
echo "| transfer line -> rounded-square | robot | seeds | first lap passes |"
echo "| --- | --- | --- | --- |"
for robot in ideal realistic; do
  robot_flags "$robot"
  read -r passed _ _ < <(transfer_passes "$transfer_seeds" --episodes 10 "${extra[@]}" -- \
    --route rounded-square "${extra[@]}")
  echo "| | $robot | $transfer_seeds | $passed |"
done
