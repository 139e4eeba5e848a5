#!/usr/bin/env bash
# The ROS driver's control-loop latency at 1 kHz on loopback (its own rosmaster and robot).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
scripts/build.sh release
exec build/tests/ros/ros_latency "$@"
