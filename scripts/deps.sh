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
  nlohmann-json3-dev
  # DART, the benchmark program's second kinematics peer (its core and URDF loader).
  libdart-dev libdart-utils-urdf-dev
  chromium
  # ROS 1 (itasc::RosDriver, `itasc sim-node`, tests/ros): roscpp and the messages it speaks,
  # tf2 for SceneElements located from TF, rosmaster for the tests' masters, roscore/roslaunch
  # and robot_state_publisher for the launch file.
  libroscpp-dev libstd-msgs-dev libsensor-msgs-dev libgeometry-msgs-dev libtf2-msgs-dev libtf2-dev
  libdiagnostic-msgs-dev python3-rosmaster python3-roslaunch rosout ros-robot-state-publisher
)
# The report viewer is bundled with Node.js tools from npm; a machine that has Node.js from
# elsewhere keeps it, a bare Debian 12 gets Debian's.
command -v node >/dev/null && command -v npm >/dev/null || PACKAGES+=(nodejs npm)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "itasc: installing Debian packages: ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "itasc: need root or sudo to install ${missing[*]}" >&2; exit 1; }
    SUDO="sudo"
  fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The report viewer's npm packages, exactly as web/report/package-lock.json pins them (again
# only when the lock file changed since the last install).
web="$(dirname "$0")/../web/report"
if [ ! -f "$web/node_modules/.package-lock.json" ] || [ "$web/package-lock.json" -nt "$web/node_modules/.package-lock.json" ]; then
  echo "itasc: installing the report viewer's npm packages (web/report/package-lock.json)"
  (cd "$web" && npm ci --no-audit --no-fund --loglevel=error)
fi
