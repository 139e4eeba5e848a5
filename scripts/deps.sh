#!/usr/bin/env bash
# Installs the Debian 12 packages the build and the tests need; does nothing when all are present.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev liblua5.4-dev liburdfdom-dev libtinyxml2-dev
  liborocos-kdl-dev libkdl-parser-dev libtinyxml-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  # The libFuzzer targets (scripts/build.sh fuzz, scripts/fuzz.sh): clang and its runtime.
  clang libclang-rt-14-dev
  graphviz
  libmujoco-dev
  # ROS 1 (itasc::RosDriver, `itasc sim-node`, tests/ros): roscpp and the messages it speaks,
  # rosmaster for the tests' masters, roscore/roslaunch and robot_state_publisher for the
  # launch file.
  libroscpp-dev libstd-msgs-dev libsensor-msgs-dev libgeometry-msgs-dev libtf2-msgs-dev
  libdiagnostic-msgs-dev python3-rosmaster python3-roslaunch rosout ros-robot-state-publisher
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "itasc: installing Debian packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "itasc: need root or sudo to install ${missing[*]}" >&2; exit 1; }
  SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
