#!/usr/bin/env bash
# The README's main command: a simulated Magni with a -10 deg/s turn-rate bias learns to drive
# straight; 1000 seeds compare the seed report's basic and optimized learners with ours (best)
# and a PI controller, on an ideal robot and on a realistic Magni (latency, limits, noise); one
# training run of best is traced, on the line, on a route (with a PI's lap) and with a flat tyre
# the odometry cannot see (without and with localization); plots, the learnt table and a summary
# land in OUT_DIR.
#
#   examples/simulator/demo.sh BUILD_DIR OUT_DIR
#
# Builds nothing: BUILD_DIR must hold qrecover-sim (cmake --build BUILD_DIR --target qrecover-sim).
set -euo pipefail

if [ $# -ne 2 ]; then
  echo "usage: $0 BUILD_DIR OUT_DIR" >&2
  exit 2
fi
build=$1
out=$2
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
sim="$build/examples/simulator/cli/qrecover-sim"
if [ ! -x "$sim" ]; then
  echo "error: $sim not found; build it first: cmake --build $build -j2 --target qrecover-sim" >&2
  exit 1
fi
# Debian's python3 carries python3-matplotlib; another python3 first on PATH may not.
python=""
for candidate in python3 /usr/bin/python3; do
  if command -v "$candidate" >/dev/null 2>&1 && "$candidate" -c "import matplotlib" 2>/dev/null; then
    python=$candidate
    break
  fi
done
if [ -z "$python" ]; then
  echo "error: no python3 with matplotlib found (apt-get install python3-matplotlib)" >&2
  exit 1
fi
mkdir -p "$out"

scenario=(--bias-deg-s -10 --speed 0.2 --period 0.2)
# The realistic Magni of docs/results.md: commands act one period late, acceleration limits,
# turn and pose noise, and a right motor at 90 %.
magni=(--latency-s 0.2 --magni-limits --turn-noise-deg-s 3 --pose-noise-m 0.005 --motor-ratio 0.9)
configs=(--config basic --config optimized --config best)

echo "== experiment: 1000 seeds each of basic, optimized and best, 10 training episodes, greedy evaluation after each"
"$sim" experiment "${configs[@]}" --seeds 1000 --max-episodes 10 --eval-every 1 \
  --seed 1 "${scenario[@]}" --json-file "$out/experiment.json" | tee "$out/experiment.txt"

echo
echo "== the same on the realistic Magni (${magni[*]})"
"$sim" experiment "${configs[@]}" --seeds 1000 --max-episodes 10 --eval-every 1 \
  --seed 1 "${scenario[@]}" "${magni[@]}" --json-file "$out/experiment_magni.json" |
  tee "$out/experiment_magni.txt"

echo
echo "== train: one realistic Magni, best learner, seed 1 (every step in $out/trajectory.csv)"
"$sim" train --config best --episodes 10 --eval-every 1 --seed 1 --eval-untrained \
  "${scenario[@]}" "${magni[@]}" --trajectory-csv "$out/trajectory.csv" \
  --qtable "$out/best.qtable" --force-new >"$out/train.txt"
grep -E "evaluate|summary" "$out/train.txt"

echo
echo "== a route: the same Magni learns the rounded square (4 m sides, 0.5 m corner arcs), lap after lap"
"$sim" train --config best --episodes 3 --eval-every 1 --seed 1 --eval-untrained \
  --route rounded-square "${scenario[@]}" "${magni[@]}" \
  --trajectory-csv "$out/route_trajectory.csv" >"$out/route_train.txt"
grep -E "evaluate|summary" "$out/route_train.txt"
"$sim" experiment --config best --seeds 1 --max-episodes 1 --seed 1 --route rounded-square \
  "${scenario[@]}" "${magni[@]}" --pi-trajectory-csv "$out/route_pi.csv" >/dev/null

echo
echo "== the true line: a flat tyre (--wheel-radius-scale 0.97) the odometry cannot see, on the same Magni"
flat=(--bias-deg-s 0 --speed 0.2 --period 0.2 --wheel-radius-scale 0.97)
echo "-- on odometry alone"
"$sim" train --config best --episodes 4 --eval-every 1 --seed 1 --eval-untrained "${flat[@]}" \
  "${magni[@]}" --trajectory-csv "$out/flat_tyre_odometry.csv" >"$out/flat_tyre_odometry.txt"
grep -E "summary" "$out/flat_tyre_odometry.txt"
echo "-- with a localizer's fixes at 5 Hz (2 cm, 1 deg, 0.2 s late) fused with the odometry"
"$sim" train --config best --episodes 4 --eval-every 1 --seed 1 --eval-untrained "${flat[@]}" \
  "${magni[@]}" --localization-hz 5 --trajectory-csv "$out/flat_tyre_localized.csv" \
  >"$out/flat_tyre_localized.txt"
grep -E "summary" "$out/flat_tyre_localized.txt"

echo
echo "== plots"
"$python" "$here/plots/plot_results.py" --trajectory-csv "$out/trajectory.csv" \
  --experiment-json "$out/experiment.json" --qtable "$out/best.qtable" --out "$out"
"$python" "$here/plots/plot_results.py" --experiment-json "$out/experiment_magni.json" \
  --curves-name learning_curves_magni.png --out "$out"
"$python" "$here/plots/plot_results.py" --route-trajectory-csv "$out/route_trajectory.csv" \
  --pi-trajectory-csv "$out/route_pi.csv" --out "$out"
"$python" "$here/plots/plot_results.py" --trajectory-csv "$out/flat_tyre_odometry.csv" \
  --trajectories-name flat_tyre_odometry.png --out "$out" \
  --trajectories-title "A flat tyre on odometry alone: it passes on the odometry, the robot curves away"
"$python" "$here/plots/plot_results.py" --trajectory-csv "$out/flat_tyre_localized.csv" \
  --trajectories-name flat_tyre_localized.png --out "$out" \
  --trajectories-title "The same flat tyre with a localizer at 5 Hz: the robot learns the true line"

echo
echo "== summary"
for json_file in "$out/experiment.json" "$out/experiment_magni.json"; do
echo "-- $json_file"
"$python" - "$json_file" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
by_name = {c["name"]: c for c in j["configs"]}
for c in j["configs"]:
    e = c["episodes_to_learn"]
    print(f"{c['name']:>9}: learned in {100 * c['learned_fraction']:.1f} % of {c['seeds']} seeds; "
          f"episodes to learn mean {e['mean']:.2f} (95 % CI {e['ci95'][0]:.2f}-{e['ci95'][1]:.2f}), "
          f"median {e['median']:g}, p90 {e['p90']:g}; forgot {100 * c['forgot_fraction']:.1f} %; "
          f"final RMS {1000 * c['final_rms_cross_track_m']['median']:.1f} mm")
if "basic" in by_name and "optimized" in by_name:
    b = by_name["basic"]["episodes_to_learn"]["mean"]
    o = by_name["optimized"]["episodes_to_learn"]["mean"]
    print(f"optimized vs basic: {100 * (1 - o / b):.0f} % fewer training episodes "
          f"(the seed report, on its robot: 39 %)")
    if "best" in by_name and by_name["best"]["episodes_to_learn"]["mean"] is not None:
        m = by_name["best"]["episodes_to_learn"]["mean"]
        print(f"best vs basic: {100 * (1 - m / b):.0f} % fewer; "
              f"best vs optimized: {100 * (1 - m / o):.0f} % fewer "
              f"(over the seeds that learned: see 'learned' above)")
pi = j["pi_baseline"]
if pi:
    print(f"PI baseline (no learning): median final RMS "
          f"{1000 * pi['final_rms_cross_track_m']['median']:.2f} mm")
print(f"{j['steps']} simulated steps in {j['wall_seconds']:.2f} s: "
      f"{j['steps_per_second'] / 1e6:.1f} million steps/s on {j['threads']} threads")
PY
done
echo "files in $out: experiment.json experiment.txt experiment_magni.json experiment_magni.txt"
echo "  trajectory.csv train.txt best.qtable trajectories.png learning_curves.png"
echo "  learning_curves_magni.png table.png route_trajectory.csv route_train.txt route_pi.csv"
echo "  route_laps.png flat_tyre_odometry.csv flat_tyre_odometry.txt flat_tyre_odometry.png"
echo "  flat_tyre_localized.csv flat_tyre_localized.txt flat_tyre_localized.png"
