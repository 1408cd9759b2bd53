#!/usr/bin/env bash
# A table learnt at one speed, driven at another (train --use-other-speed): per cell, SEEDS
# seeds (100 unless given; one process per seed and step) each learn 3 laps of the rounded square
# at the learning speed (bias -10 deg/s, no evaluation), then drive one greedy lap at the driving
# speed with that table. One Markdown row per cell: the seeds whose lap passes (within 5 cm,
# the lane untouched), those whose lap stays within 5 cm, and the median RMS of that lap; the
# rows at equal speeds are the baseline.
#
#   [ROBOTS="ideal realistic"] benchmarks/speed_transfer.sh BUILD_DIR [SEEDS]
set -euo pipefail

source "$(dirname "$0")/sim_env.sh" "$1" "${2:-100}"

echo "| robot | learnt at (m/s) | driven at (m/s) | seeds | first lap passes | within 5 cm | RMS median (mm) |"
echo "| --- | --- | --- | --- | --- | --- | --- |"
for robot in ${ROBOTS:-ideal realistic}; do
  robot_flags "$robot"
  for pair in 0.1:0.1 0.2:0.2 0.4:0.4 0.2:0.1 0.2:0.3 0.2:0.4 0.1:0.2 0.4:0.2 0.1:0.4 0.4:0.1; do
    learnt=${pair%:*}
    driven=${pair#*:}
    read -r passed inside rms < <(transfer_passes "$seeds" --episodes 3 --route rounded-square \
      --bias-deg-s -10 --speed "$learnt" "${extra[@]}" -- --route rounded-square \
      --bias-deg-s -10 --speed "$driven" --use-other-speed "${extra[@]}")
    echo "| $robot | $learnt | $driven | $seeds | $passed | $inside | $rms |"
  done
done
