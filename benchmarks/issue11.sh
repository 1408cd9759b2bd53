#!/usr/bin/env bash
# The measurements of docs/readaptation.md (issue 11, "Keep learning on the robot"): best
# after a damage change against best learnt from scratch, shuttle training without resets, and
# best's tracking against the PI baseline over the bias range. 1000 seeds per row, --seed 1.
# Prints Markdown tables.
#
#   benchmarks/issue11.sh BUILD_DIR [SEEDS]
set -euo pipefail

# shellcheck source=sim_env.sh
source "$(dirname "$0")/sim_env.sh" "$@"

# One experiment's first configuration and PI baseline as "learned mean p90 forgot rms pi
# readapt detect_steps false_alarms" (mm, %; "-" where the run has none).
row() {
  "$sim" experiment --config best --seeds "$seeds" --eval-every 1 --seed 1 --json "$@" |
    "$python" -c '
import json, sys
j = json.load(sys.stdin)
c, pi = j["configs"][0], j.get("pi_baseline")
e = c["episodes_to_learn"]
r = c.get("readapt_episodes")
d = c.get("change_detection", {})
f = lambda v, k=2: "-" if v is None else f"{v:.{k}f}"
pct = lambda v: "%.1f %%" % (100 * (v or 0))
print(pct(c["learned_fraction"]), f(e["mean"]), f(e["p90"], 0), pct(c["forgot_fraction"]),
      f(1000 * c["final_rms_cross_track_m"]["median"]),
      f(1000 * pi["final_rms_cross_track_m"]["median"]) if pi else "-",
      f(r["median"], 1) if r else "-",
      f(d["delay_steps"]["median"], 0) if "delay_steps" in d else "-",
      pct(d["false_alarm_fraction"]) if d else "-", sep=" | ")'
}

echo "### Damage that changes sign: best re-adapts (ideal robot, change after 12 training episodes, up to 30)"
echo
echo "| before -> after (deg/s) | extra | re-learnt RMS (mm) | from scratch RMS (mm) | ratio | passes again after (median) | detected after (median steps) | false alarms |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
for pair in "-10 8" "-10 12" "-10 15" "-10 18" "-20 12" "-5 20" "10 -8" "10 -12" "10 -18" "20 -12" "5 -20" \
  "-10 12 realistic" "10 -12 realistic" "-10 12 latency"; do
  set -- $pair
  extra=()
  label="ideal"
  [ "${3:-}" = realistic ] && extra=("${realistic_magni[@]}") && label="realistic Magni"
  [ "${3:-}" = latency ] && extra=(--latency-s 0.2) && label="latency 0.2 s"
  IFS='|' read -r -a a <<<"$(row --max-episodes 30 --bias-deg-s "$1" --change-at-episode 12 --bias-after-deg-s "$2" "${extra[@]}")"
  IFS='|' read -r -a b <<<"$(row --max-episodes 30 --bias-deg-s "$2" "${extra[@]}")"
  ratio=$("$python" -c "a, b = float('${a[4]}'), float('${b[4]}'); print('-' if b == 0 else f'{a / b:.2f}')")
  echo "| $1 -> $2 | $label | ${a[4]} | ${b[4]} | $ratio | ${a[6]} | ${a[7]} | ${a[8]} |"
done

echo
echo "### Re-adaptation ablation (-10 -> +12 deg/s after 12 training episodes, up to 30)"
echo
echo "| robot | mechanism | re-learnt RMS (mm) | passes again after (median) | detected after (median steps) | false alarms |"
echo "| --- | --- | --- | --- | --- | --- |"
for robot in ideal latency realistic; do
  extra=()
  [ "$robot" = realistic ] && extra=("${realistic_magni[@]}")
  [ "$robot" = latency ] && extra=(--latency-s 0.2)
  for mech in "none|--detect-change off" "detector alone (table kept)|--reopen-keep-visits 1 --reopen-keep-values 1" \
    "re-opening alone (told of the change)|--detect-change off --reopen-at-change" "both (best)|"; do
    label="${mech%%|*}"
    # shellcheck disable=SC2086 # the flags are words
    IFS='|' read -r -a a <<<"$(row --max-episodes 30 --bias-deg-s -10 --change-at-episode 12 --bias-after-deg-s 12 "${extra[@]}" ${mech#*|})"
    echo "| $robot | $label | ${a[4]} | ${a[6]} | ${a[7]} | ${a[8]} |"
  done
done

echo
echo "### Shuttle: training without resets (up to 10 training legs)"
echo
echo "| damage | learned | mean legs | p90 | forgot | RMS (mm) |"
echo "| --- | --- | --- | --- | --- | --- |"
for bias in -20 -10 -5 5 10 20; do
  for env in ideal realistic; do
    extra=(--motor-ratio 0.8)
    [ "$env" = realistic ] && extra=("${realistic_magni[@]}")
    IFS='|' read -r -a a <<<"$(row --max-episodes 10 --shuttle --bias-deg-s "$bias" "${extra[@]}")"
    echo "| $env, bias $bias, ratio $([ "$env" = realistic ] && echo 0.9 || echo 0.8) | ${a[0]} | ${a[1]} | ${a[2]} | ${a[3]} | ${a[4]} |"
  done
done

echo
echo "### Tracking against the PI baseline (ideal robot, up to 10 training episodes)"
echo
echo "| bias (deg/s) | motor ratio | learned | mean episodes | best RMS (mm) | PI RMS (mm) | ratio |"
echo "| --- | --- | --- | --- | --- | --- | --- |"
for bias in -20 -17 -13 -10 -7 -3 3 7 10 13 17 20; do
  for ratio in 1.0 0.8; do
    IFS='|' read -r -a a <<<"$(row --max-episodes 10 --bias-deg-s "$bias" --motor-ratio "$ratio")"
    r=$("$python" -c "a, b = float('${a[4]}'), float('${a[5]}'); print('-' if b == 0 else f'{a / b:.2f}')")
    echo "| $bias | $ratio | ${a[0]} | ${a[1]} | ${a[4]} | ${a[5]} | $r |"
  done
done
