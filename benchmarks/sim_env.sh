# Sourced by the measurement scripts that take "BUILD_DIR [SEEDS]": sets sim (the qrecover-sim
# binary), seeds (1000 unless given), python (Debian's, which has matplotlib and json) and
# realistic_magni (the flags of docs/results.md's realistic Magni).
#
#   source "$(dirname "$0")/sim_env.sh" "$@"
[ $# -ge 1 ] || { echo "usage: $0 BUILD_DIR [SEEDS]" >&2; exit 2; }
sim="$1/examples/simulator/cli/qrecover-sim"
seeds="${2:-1000}"
[ -x "$sim" ] || { echo "error: $sim not found (cmake --build $1 --target qrecover-sim)" >&2; exit 1; }
python=/usr/bin/python3
# The realistic Magni: commands 0.2 s late, acceleration limits, turn and pose noise, a right motor
# at 90 %.
realistic_magni=(--latency-s 0.2 --magni-limits --turn-noise-deg-s 3 --pose-noise-m 0.005 --motor-ratio 0.9)
# robot_flags ROBOT [FLAG...]: sets `extra` to the realistic Magni's flags for ROBOT "realistic",
# else to the FLAGs (the ideal robot's: none, or its latency).
robot_flags() {
  local robot="$1"
  shift
  if [ "$robot" = realistic ]; then extra=("${realistic_magni[@]}"); else extra=("$@"); fi
}
# The routes of the scripts that cover the named closed routes: ROUTES, else all three.
routes="${ROUTES:-rounded-square figure-eight square}"
# transfer_passes SEEDS LEARN_FLAGS... -- USE_FLAGS...: per seed S in 1..SEEDS (one process
# each), `train --config best --seed S --eval-every 0 --qtable T LEARN_FLAGS` learns a table,
# then `train --config best --seed S --episodes 1 --eval-every 0 --eval-untrained --qtable T
# USE_FLAGS` drives one greedy episode with it. Prints the seeds whose episode passes, the seeds
# whose episode stays within 5 cm (passing or not: the pass rule also fails an episode the lane
# touched) and the median of its RMS cross-track in mm.
transfer_passes() {
  local count="$1"
  shift
  local learn=() use=()
  while [ $# -gt 0 ] && [ "$1" != -- ]; do learn+=("$1"); shift; done
  shift
  use=("$@")
  local work passed=0 inside=0 rms=()
  work=$(mktemp -d)
  for seed in $(seq 1 "$count"); do
    "$sim" train --config best --seed "$seed" --eval-every 0 --qtable "$work/t$seed" --quiet \
      "${learn[@]}" > /dev/null
    local out
    out=$("$sim" train --config best --seed "$seed" --episodes 1 --eval-every 0 --eval-untrained \
      --qtable "$work/t$seed" "${use[@]}")
    local first
    first=$(grep -m1 '^episode    1 evaluate ' <<< "$out")
    if grep -q ' pass ' <<< "$first"; then passed=$((passed + 1)); fi
    if awk '{ if (match($0, /max\|xt\| +[0-9.]+/)) { split(substr($0, RSTART, RLENGTH), f, " ");
               exit !(f[2] < 50) } exit 1 }' <<< "$first"; then inside=$((inside + 1)); fi
    rms+=("$(sed -E 's/.* RMS +([0-9.]+) mm.*/\1/' <<< "$first")")
  done
  rm -rf "$work"
  echo "$passed $inside $(printf '%s\n' "${rms[@]}" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}')"
}
