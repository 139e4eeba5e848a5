#!/usr/bin/env bash
# The main job: set up, build, and run the drawer-opening example.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
scripts/build.sh release
exec build/itasc run examples/02_open_drawer/app.lua "$@"
