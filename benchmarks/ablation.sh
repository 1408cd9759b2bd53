#!/usr/bin/env bash
# The ablation of docs/results.md ("What each mechanism buys"): every configuration (the seed's
# two, each new mechanism added alone to optimized, best, and best with each choice undone) in
# six scenarios, 1000 seeds each, up to 10 training episodes, a greedy evaluation after each.
# Writes OUT_DIR/<scenario>/<label>.json (the runner's JSON) and prints one Markdown table per
# scenario.
#
#   benchmarks/ablation.sh BUILD_DIR OUT_DIR [SEEDS]
#   ONLY='directed' benchmarks/ablation.sh ...   # only the rows whose label contains ONLY
set -euo pipefail

[ $# -ge 2 ] || { echo "usage: $0 BUILD_DIR OUT_DIR [SEEDS]" >&2; exit 2; }
sim="$1/examples/simulator/cli/qrecover-sim"
out="$2"
seeds="${3:-1000}"
[ -x "$sim" ] || { echo "error: $sim not found (cmake --build $1 --target qrecover-sim)" >&2; exit 1; }

declare -A scenarios=(
  [ideal]="--bias-deg-s -10"
  [ideal-between-actions]="--bias-deg-s -13"
  [latency-1-period]="--bias-deg-s -10 --latency-steps 1"
  [latency-half-period]="--bias-deg-s -10 --latency-s 0.1"
  [latency-and-limits]="--bias-deg-s -10 --latency-s 0.2 --magni-limits"
  [realistic-magni]="--bias-deg-s -10 --latency-s 0.2 --magni-limits --turn-noise-deg-s 3 --pose-noise-m 0.005 --motor-ratio 0.9"
)
order=(ideal ideal-between-actions latency-1-period latency-half-period latency-and-limits realistic-magni)

# label|flags: the configuration is the flags' --config with the flags after it applied.
configs=(
  "basic|--config basic"
  "optimized|--config optimized"
  "optimized + epsilon-greedy 0.2|--config optimized --explorer epsilon-greedy --epsilon-start 0.2"
  "optimized + count-bonus 1|--config optimized --explorer count-bonus --count-bonus 1"
  "optimized + directed 1|--config optimized --explorer directed --count-bonus 1"
  "optimized + exploit tried only|--config optimized --exploit-tried-only true"
  "optimized + combined-angle reward|--config optimized --reward combined-angle"
  "optimized + predicted state|--config optimized --predict-state true"
  "optimized + delayed reward|--config optimized --delay-reward true"
  "optimized + predicted state + delayed reward|--config optimized --predict-state true --delay-reward true"
  "optimized + angle x previous action state|--config optimized --state angle-previous-action"
  "optimized + greedy after 1 pass|--config optimized --greedy-after-passes 1"
  "optimized + restore best|--config optimized --restore-best true"
  "optimized + learned trim (best's)|--config optimized --trim-gain 10 --trim-window-deg 20"
  "optimized + 2.5-degree centre bins|--config optimized --bin-edges-deg=-20,-15,-10,-5,-2.5,0,2.5,5,10,15,20"
  "best|--config best"
  "best, least-visited explorer|--config best --explorer least-visited"
  "best, directed explorer|--config best --explorer directed"
  "best, epsilon-greedy 0.2 explorer|--config best --explorer epsilon-greedy --epsilon-start 0.2"
  "best, count bonus 0.5|--config best --count-bonus 0.5"
  "best, count bonus 2|--config best --count-bonus 2"
  "best, pessimistic start (Q = -10)|--config best --initial-value -10"
  "best, greedy over all actions|--config best --exploit-tried-only false"
  "best, the seed's centred-bin reward|--config best --reward centred-bin"
  "best, measured state|--config best --predict-state false"
  "best, undelayed reward|--config best --delay-reward false"
  "best, no latency handling|--config best --predict-state false --delay-reward false"
  "best, not told the acceleration limits|--config best --known-linear-accel-m-s2 0 --known-angular-accel-deg-s2 0"
  "best, angle x previous action state|--config best --state angle-previous-action --predict-state false --delay-reward false"
  "best + greedy after 1 pass|--config best --greedy-after-passes 1"
  "best + restore best|--config best --restore-best true"
  "best, alpha floor 0.1|--config best --alpha-min 0.1"
  "best, gamma 0|--config best --gamma 0"
  "best, no trim|--config best --trim-gain 0"
  "best, trim gain 20|--config best --trim-gain 20"
  "best, trim within 5 degrees|--config best --trim-window-deg 5"
  "best, trim within 5 degrees, gain 20|--config best --trim-window-deg 5 --trim-gain 20"
  "best, the seed's 5-degree bins|--config best --bin-edges-deg=-20,-15,-10,-5,0,5,10,15,20"
  "best, no finer tracking (no trim, 5-degree bins)|--config best --trim-gain 0 --bin-edges-deg=-20,-15,-10,-5,0,5,10,15,20"
  "best + 2 deg/s actions|--config best --actions-deg-s=-50,-25,-15,-5,-2,0,2,5,15,25,50"
)

python=/usr/bin/python3
for scenario in "${order[@]}"; do
  mkdir -p "$out/$scenario"
  echo
  echo "### $scenario: \`${scenarios[$scenario]}\`"
  echo
  echo "| configuration | learned | episodes to learn: mean [95 % CI] | median | p90 | forgot | final RMS (mm) | PI RMS (mm) |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
  for entry in "${configs[@]}"; do
    label="${entry%%|*}"
    flags="${entry#*|}"
    [[ -z "${ONLY:-}" || "$label" == *"$ONLY"* ]] || continue
    file="$out/$scenario/$(echo "$label" | tr -c 'a-zA-Z0-9\n' '_').json"
    # shellcheck disable=SC2086 # the flags are words
    "$sim" experiment $flags --seeds "$seeds" --max-episodes 10 --eval-every 1 --seed 1 \
      ${scenarios[$scenario]} --json >"$file"
    "$python" - "$file" "$label" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
c = j["configs"][0]
e = c["episodes_to_learn"]
def f(v, fmt="{:.2f}"):
    return "-" if v is None else fmt.format(v)
ci = e.get("ci95") or [None, None]
pi = j.get("pi_baseline") or {}
pi_rms = pi.get("final_rms_cross_track_m", {}).get("median")
forgot = c["forgot_fraction"]  # None when no seed learned
print(f"| {sys.argv[2]} | {100 * c['learned_fraction']:.1f} % | {f(e['mean'])} [{f(ci[0])}, {f(ci[1])}] "
      f"| {f(e['median'], '{:g}')} | {f(e['p90'], '{:g}')} | {f(forgot and 100 * forgot, '{:.1f} %')} "
      f"| {1000 * c['final_rms_cross_track_m']['median']:.2f} | {f(pi_rms and 1000 * pi_rms)} |")
PY
  done
done
