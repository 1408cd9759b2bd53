#!/bin/sh
# Runs a command in a private network namespace where only loopback exists, so that the ROS
# nodes' XML-RPC servers (which bind 0.0.0.0) are reachable from nowhere else.
set -eu
if [ "$(id -u)" -eq 0 ]; then
  flags=-n
else
  flags=-rn
fi
exec unshare "$flags" sh -c 'ip link set lo up && exec "$@"' qrecover-netns "$@"
