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
