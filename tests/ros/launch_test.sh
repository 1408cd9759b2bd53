#!/bin/sh
# Runs sim_learn.launch with roslaunch (its own master on a free port) and checks that the
# learner trains, evaluates and exits, taking the launch down with it. Run it inside
# run_in_netns.sh. Also: a failing launch shows in the learner's exit_status_file, and
# latency_probe.launch ends quietly; route:= drives a lap.
# Usage: launch_test.sh <package dir> <dir of the node executables>
set -eu
pkg_dir=$(cd "$1" && pwd)
bin_dir=$(cd "$2" && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/qrecover-launch-XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM

# A minimal catkin prefix, so that roslaunch finds the nodes of this (non-catkin) build.
mkdir -p "$tmp/prefix/lib/qrecover_magni"
touch "$tmp/prefix/.catkin"
ln -s "$bin_dir/qrecover_magni_node" "$bin_dir/qrecover_fake_magni" \
  "$bin_dir/qrecover_latency_probe" "$tmp/prefix/lib/qrecover_magni/"
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_PACKAGE_PATH="$(dirname "$pkg_dir")" CMAKE_PREFIX_PATH="$tmp/prefix"
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1 ROS_HOME="$tmp/home"
export ROS_LOG_DIR="$tmp/home/log"

# The learner's one line per episode (the JSON goes to /qrecover/episode).
count() { grep -c "$1" "$2" || true; }

status=0
timeout -s INT -k 10 180 roslaunch qrecover_magni sim_learn.launch time_scale:=10 \
  episodes:=2 eval_every:=2 bias_deg_s:=-10 qtable_path:="$tmp/sim.qtable" \
  exit_status_file:="$tmp/learner.status" > "$tmp/launch.log" 2>&1 || status=$?
episodes=$(count 'qrecover: training episode ' "$tmp/launch.log")
evaluations=$(count 'qrecover: evaluation [0-9]* \(passed\|failed\)' "$tmp/launch.log")
# A normal finish ends the launch quietly: no "REQUIRED process [...] has died!".
required=$(count 'REQUIRED process' "$tmp/launch.log")
learner_status=$(cat "$tmp/learner.status" 2>/dev/null || echo none)
if [ "$status" -ne 0 ] || [ "$episodes" -ne 2 ] || [ "$evaluations" -ne 1 ] ||
   [ ! -s "$tmp/sim.qtable" ] || [ "$required" -ne 0 ] || [ "$learner_status" != 0 ]; then
  echo "roslaunch exit $status, $episodes training episodes, $evaluations evaluations," \
       "$required REQUIRED lines, learner status $learner_status"
  tail -40 "$tmp/launch.log"
  exit 1
fi
echo "sim_learn.launch: 2 training episodes and 1 evaluation, table saved, launch ended"

# mode:=evaluate reaches the node: evaluations only, and the table stays byte for byte.
cp "$tmp/sim.qtable" "$tmp/before.qtable"
timeout -s INT -k 10 120 roslaunch qrecover_magni sim_learn.launch time_scale:=10 \
  mode:=evaluate episodes:=2 qtable_path:="$tmp/sim.qtable" > "$tmp/eval.log" 2>&1 || status=$?
episodes=$(count 'qrecover: training episode ' "$tmp/eval.log")
evaluations=$(count 'qrecover: evaluation [0-9]* \(passed\|failed\)' "$tmp/eval.log")
if [ "$status" -ne 0 ] || [ "$episodes" -ne 0 ] || [ "$evaluations" -ne 2 ] ||
   ! cmp -s "$tmp/before.qtable" "$tmp/sim.qtable"; then
  echo "mode:=evaluate: roslaunch exit $status, $episodes training episodes, $evaluations evaluations"
  cmp "$tmp/before.qtable" "$tmp/sim.qtable" || true
  tail -40 "$tmp/eval.log"
  exit 1
fi
echo "sim_learn.launch mode:=evaluate: 2 evaluations, the table byte for byte as it was"

# route:= reaches both nodes past config/learner.yaml: a training episode is the lap (15.14 m),
# the fake Magni starts on the route and is reset once.
timeout -s INT -k 10 120 roslaunch qrecover_magni sim_learn.launch time_scale:=10 \
  route:=rounded-square episodes:=1 eval_every:=0 > "$tmp/route.log" 2>&1 || status=$?
laps=$(count 'qrecover: training episode 0 .*: terminated after [0-9]* steps, 15\.[1-9][0-9] m' "$tmp/route.log")
resets=$(count 'qrecover_fake_magni: reset ' "$tmp/route.log")
if [ "$status" -ne 0 ] || [ "$laps" -ne 1 ] || [ "$resets" -ne 1 ]; then
  echo "route:=rounded-square: roslaunch exit $status, $laps laps, $resets resets"
  tail -40 "$tmp/route.log"
  exit 1
fi
echo "sim_learn.launch route:=rounded-square: a training episode is the lap, one reset"

# A scripted launch that fails: roslaunch itself returns 0, the learner's status file says 2.
timeout -s INT -k 10 120 roslaunch qrecover_magni sim_learn.launch time_scale:=10 \
  episodes:=2.5 exit_status_file:="$tmp/refused.status" > "$tmp/refused.log" 2>&1 || status=$?
refused_status=$(cat "$tmp/refused.status" 2>/dev/null || echo none)
if [ "$status" -ne 0 ] || [ "$refused_status" != 2 ] || ! grep -q 'episodes = 2.5' "$tmp/refused.log"; then
  echo "episodes:=2.5: roslaunch exit $status, learner status $refused_status"
  tail -40 "$tmp/refused.log"
  exit 1
fi
echo "sim_learn.launch episodes:=2.5: roslaunch exit 0, the learner's status file 2"

# latency_probe.launch against a fake Magni (its own master: the launch must not start one)
# ends quietly after its report.
rosmaster --core -p "$port" > "$tmp/master.log" 2>&1 &
master=$!
python3 -c 'import socket, sys, time
for _ in range(1500):
    try:
        socket.create_connection(("127.0.0.1", int(sys.argv[1])), 1).close()
        sys.exit(0)
    except OSError:
        time.sleep(0.01)
sys.exit("rosmaster did not start")' "$port"
# No latency and no ramp (the fake's defaults are the Magni's): the short steps below settle.
"$bin_dir/qrecover_fake_magni" _latency_s:=0 _acceleration_limits:=false > "$tmp/fake.log" 2>&1 &
fake=$!
trap 'kill "$fake" "$master" 2>/dev/null; rm -rf "$tmp"' EXIT INT TERM
timeout -s INT -k 10 120 roslaunch qrecover_magni latency_probe.launch floor_is_clear:=true \
  steps:=2 max_steps:=2 settle_s:=0.3 hold_s:=0.5 > "$tmp/probe.log" 2>&1 || status=$?
required=$(count 'REQUIRED process' "$tmp/probe.log")
if [ "$status" -ne 0 ] || [ "$required" -ne 0 ] || ! grep -q 'qrecover latency probe:' "$tmp/probe.log"; then
  echo "latency_probe.launch: roslaunch exit $status, $required REQUIRED lines"
  tail -40 "$tmp/probe.log"
  exit 1
fi
echo "latency_probe.launch: the report, then the launch ended without a REQUIRED line"
