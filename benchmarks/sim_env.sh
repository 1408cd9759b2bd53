# Sourced by the measurement scripts that take "BUILD_DIR [SEEDS]": sets sim (the qrecover-sim
# binary), seeds (1000 unless given) and python (Debian's, which has matplotlib and json).
#
#   source "$(dirname "$0")/sim_env.sh" "$@"
[ $# -ge 1 ] || { echo "usage: $0 BUILD_DIR [SEEDS]" >&2; exit 2; }
sim="$1/examples/simulator/cli/qrecover-sim"
seeds="${2:-1000}"
[ -x "$sim" ] || { echo "error: $sim not found (cmake --build $1 --target qrecover-sim)" >&2; exit 1; }
python=/usr/bin/python3
