#!/usr/bin/env bash
# Does best learn the true line when its odometry is corrected by a localizer (issue 25)? The
# damages odometry cannot see (a flat tyre, a yaw drift) on the ideal robot and the realistic
# Magni; localization none, 5 Hz and 1 Hz (2 cm, 1 deg, 0.2 s late), the fusion's blend (1 s)
# against the naive jump (0 s); and the seed's bias alone, with and without localization.
# 1000 seeds each, up to 10 training episodes, a greedy evaluation every 2; the experiment's
# default bias of -10 deg/s on in every cell. One Markdown row per cell: the reported (odometry
# or fused) and the true figures, RMS in mm (median over the seeds), the largest true
# |cross-track| of the whole run (median/p90/max):
#   robot | damage | localization | blend | learned | true learned | true episodes median/p90 |
#   RMS | true RMS | PI true RMS | true max
#
# Then the routes (ROUTES, default all three: rounded-square figure-eight square) with the flat
# tyre, without and with 5 Hz localization: up to 3 training laps, a greedy lap after each (the
# routes' protocol, benchmarks/routes.sh), "true episodes" counting laps.
#
#   [ROUTES="..."] benchmarks/localization.sh BUILD_DIR [SEEDS]
set -euo pipefail

source "$(dirname "$0")/sim_env.sh" "$@"

row() {  # robot damage localization blend -- flags...
  local robot="$1" damage="$2" loc="$3" blend="$4"
  shift 5
  "$sim" experiment --config best --seeds "$seeds" "${protocol[@]}" --seed 1 "$@" --json |
    "$python" -c "
import json, sys
j = json.load(sys.stdin)
c, pi = j['configs'][0], j['pi_baseline']
mm = lambda v: '-' if v is None else f'{1000 * v:.1f}'
e = c['true_episodes_to_learn']
ep = '-' if e['n'] == 0 else f\"{e['median']:.0f}/{e['p90']:.0f}\"
t = c['true_max_cross_track_m']
print(f\"| $robot | $damage | $loc | $blend | {100 * c['learned_fraction']:.1f} % \"
      f\"| {100 * c['true_learned_fraction']:.1f} % | {ep} \"
      f\"| {mm(c['final_rms_cross_track_m']['median'])} \"
      f\"| {mm(c['final_true_rms_cross_track_m']['median'])} \"
      f\"| {mm(pi['final_true_rms_cross_track_m']['median'])} \"
      f\"| {'/'.join(f'{1000 * t[k]:.0f}' for k in ('median', 'p90', 'max'))} |\")"
}

protocol=(--max-episodes 10 --eval-every 2)
echo "| robot | damage | localization | blend (s) | learned | true learned | true episodes median/p90 | RMS (mm) | true RMS (mm) | PI true RMS (mm) | true max (mm) |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for robot in ideal realistic; do
  robot_flags "$robot"
  for damage in "flat tyre 0.97" "yaw drift 2 deg/m"; do
    case "$damage" in
      flat*) flags=(--wheel-radius-scale 0.97) ;;
      yaw*) flags=(--odom-yaw-drift-deg-per-m 2) ;;
    esac
    row "$robot" "$damage" none - -- "${flags[@]}" "${extra[@]}"
    for hz in 5 1; do
      for blend in 1 0; do
        row "$robot" "$damage" "$hz Hz" "$blend" -- "${flags[@]}" "${extra[@]}" \
          --localization-hz "$hz" --localization-blend-s "$blend"
      done
    done
  done
done
row ideal "bias -10 deg/s only" none - --
row ideal "bias -10 deg/s only" "5 Hz" 1 -- --localization-hz 5
for hz in 5 1; do
  for blend in 0.25 0.5 2 4; do
    row realistic "flat tyre 0.97" "$hz Hz" "$blend" -- --wheel-radius-scale 0.97 \
      "${realistic_magni[@]}" --localization-hz "$hz" --localization-blend-s "$blend"
  done
done

echo
echo "| route | robot | damage | localization | blend (s) | learned | true learned | true laps median/p90 | RMS (mm) | true RMS (mm) | PI true RMS (mm) | true max (mm) |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
protocol=(--max-episodes 3 --eval-every 1)
for route in ${ROUTES:-rounded-square figure-eight square}; do
  for robot in ideal realistic; do
    robot_flags "$robot"
    row "$route | $robot" "flat tyre 0.97" none - -- --wheel-radius-scale 0.97 \
      --route "$route" "${extra[@]}"
    row "$route | $robot" "flat tyre 0.97" "5 Hz" 1 -- --wheel-radius-scale 0.97 \
      --route "$route" "${extra[@]}" --localization-hz 5
  done
done
