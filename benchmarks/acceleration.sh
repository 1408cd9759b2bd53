#!/usr/bin/env bash
# The measurements of docs/acceleration.md: best told the base's
# acceleration limits (the prediction follows the ramp) against best not told them, on robots
# with the Magni's limits (1.1 m/s^2, 5 rad/s^2 = 286.5 deg/s^2), and what a wrong value costs.
# 1000 seeds per row, --seed 1, a greedy evaluation after every training episode. Prints Markdown.
#
#   benchmarks/acceleration.sh BUILD_DIR [SEEDS]
set -euo pipefail

# shellcheck source=sim_env.sh
source "$(dirname "$0")/sim_env.sh" "$@"
noise=(--turn-noise-deg-s 3 --pose-noise-m 0.005 --motor-ratio 0.9)

# One experiment as "learned | mean [CI] | p90 | forgot | RMS | PI RMS | false alarms".
row() {
  "$sim" experiment --config best --seeds "$seeds" --max-episodes 10 --eval-every 1 --seed 1 \
    --json "$@" |
    "$python" -c '
import json, sys
j = json.load(sys.stdin)
c, pi = j["configs"][0], j["pi_baseline"]
e = c["episodes_to_learn"]
d = c.get("change_detection", {})
pct = lambda v: "%.1f %%" % (100 * v)
print(pct(c["learned_fraction"]), "%.2f [%.2f, %.2f]" % (e["mean"], *e["ci95"]), "%.0f" % e["p90"],
      pct(c["forgot_fraction"]), "%.2f" % (1000 * c["final_rms_cross_track_m"]["median"]),
      "%.2f" % (1000 * pi["final_rms_cross_track_m"]["median"]),
      pct(d["false_alarm_fraction"]) if d else "-", sep=" | ")'
}

told_none=(--known-linear-accel-m-s2 0 --known-angular-accel-deg-s2 0)

echo "### Told the limits or not (bias -10 deg/s, the Magni's acceleration limits)"
echo
echo "| robot | learner told | learned | mean episodes [95% CI] | p90 | forgot | RMS (mm) | PI RMS (mm) | false alarms |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for robot in "latency 0.1 s" "latency 0.2 s" "realistic Magni" "realistic Magni, shuttle"; do
  case "$robot" in
    "latency 0.1 s") args=(--latency-s 0.1) ;;
    "latency 0.2 s") args=(--latency-s 0.2) ;;
    "realistic Magni") args=(--latency-s 0.2 "${noise[@]}") ;;
    "realistic Magni, shuttle") args=(--latency-s 0.2 "${noise[@]}" --shuttle) ;;
  esac
  echo "| $robot | latency only | $(row --bias-deg-s -10 --magni-limits "${args[@]}" "${told_none[@]}") |"
  echo "| $robot | latency and limits | $(row --bias-deg-s -10 --magni-limits "${args[@]}") |"
done

echo
echo "### A wrong angular limit (realistic Magni: true 286.5 deg/s^2, latency 0.2 s; the forward limit told right, 1.1 m/s^2)"
echo
echo "| told (deg/s^2) | told latency (s) | learned | mean episodes [95% CI] | p90 | forgot | RMS (mm) | PI RMS (mm) | false alarms |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for told in "0 0.2" "143 0.2" "286.5 0.2" "573 0.2" "1146 0.2" "286.5 0.15" "286.5 0.25" "0 0.25"; do
  set -- $told
  echo "| $1 | $2 | $(row --bias-deg-s -10 --magni-limits --latency-s 0.2 "${noise[@]}" \
    --known-angular-accel-deg-s2 "$1" --known-latency-s "$2") |"
done

echo
echo "### Told limits the robot does not have (ideal robot, no limits)"
echo
echo "| robot | learner told | learned | mean episodes [95% CI] | p90 | forgot | RMS (mm) | PI RMS (mm) | false alarms |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for lat in 0 0.2; do
  echo "| latency $lat s | nothing | $(row --bias-deg-s -10 --latency-s $lat) |"
  echo "| latency $lat s | 1.1 m/s^2, 286.5 deg/s^2 | $(row --bias-deg-s -10 --latency-s $lat \
    --known-linear-accel-m-s2 1.1 --known-angular-accel-deg-s2 286.5) |"
done
