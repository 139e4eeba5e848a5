#!/usr/bin/env bash
# Start-up of the program `itasc generate --target cpp` makes against `itasc run`, whole process
# to the first cycle (--duration of one period), on the same model, side by side:
#   bench/codegen_startup.sh [build-dir] [app.lua] [runs]
# Installs the build into a temporary prefix, generates and builds the program against it, then
# times `runs` starts of each (median, and the ratio).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}" app="${2:-examples/02_open_drawer/app.lua}" runs="${3:-11}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
"$build/itasc" generate "$app" --target cpp -o "$work/app" >/dev/null
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S "$work/app" -B "$work/app/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" "${launcher[@]}" >/dev/null
cmake --build "$work/app/build" >/dev/null

median() { sort -n | awk '{v[NR]=$1} END {print v[int((NR+1)/2)]}'; }
time_ms() {  # command... -> wall milliseconds of one run
  local t0 t1
  t0=$(date +%s%N)
  "$@" --duration 0.001 --quiet >/dev/null
  t1=$(date +%s%N)
  echo $(((t1 - t0) / 1000000))
}
gen=() run=()
for _ in $(seq "$runs"); do
  gen+=("$(time_ms "$work/app/build/app")")
  run+=("$(time_ms "$build/itasc" run "$app")")
done
g=$(printf '%s\n' "${gen[@]}" | median)
r=$(printf '%s\n' "${run[@]}" | median)
echo "start-up to the first cycle, median of $runs: generated program ${g} ms, itasc run ${r} ms" \
  "($(awk -v r="$r" -v g="$g" 'BEGIN {printf "%.1f", (g > 0 ? r / g : 0)}')x)"
