#!/bin/sh
# Builds examples/magni_ros as the catkin package qrecover_magni in a fresh workspace, as a
# Magni owner would (clone qrecover into ~/catkin_ws/src, catkin_make), and checks the nodes.
# Usage: catkin_make_test.sh <repository root>
set -eu
repo=$(cd "$1" && pwd)
ws=$(mktemp -d "${TMPDIR:-/tmp}/qrecover-catkin-XXXXXX")
trap 'rm -rf "$ws"' EXIT INT TERM
mkdir -p "$ws/src/qrecover"
# Only the sources, as a clone has them (no build trees).
for entry in CMakeLists.txt LICENSE cmake include examples; do
  ln -s "$repo/$entry" "$ws/src/qrecover/$entry"
done
cd "$ws"
export ROS_HOME="$ws/ros_home" ROS_LOG_DIR="$ws/ros_home/log"
timeout 1500 catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release \
  -j2 > "$ws/catkin_make.log" 2>&1 || { tail -50 "$ws/catkin_make.log"; exit 1; }
for node in qrecover_magni_node qrecover_fake_magni qrecover_latency_probe; do
  exe="$ws/devel/lib/qrecover_magni/$node"
  if [ ! -x "$exe" ]; then
    echo "catkin_make did not produce $exe"
    tail -50 "$ws/catkin_make.log"
    exit 1
  fi
done
# The package is found by name in the devel space (what roslaunch's $(find) relies on).
set +u  # catkin's setup.sh reads unset variables
CATKIN_SHELL=sh . "$ws/devel/setup.sh"
set -u
case ":${ROS_PACKAGE_PATH:-}:" in
  *"$ws/src/qrecover/examples/magni_ros"*|*"$ws/src"*) ;;
  *) echo "qrecover_magni is not on ROS_PACKAGE_PATH: ${ROS_PACKAGE_PATH:-}"; exit 1 ;;
esac
echo "catkin_make built qrecover_magni (qrecover_magni_node, qrecover_fake_magni, qrecover_latency_probe) in $ws"
