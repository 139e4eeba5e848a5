#!/usr/bin/env bash
# Runs one libFuzzer target of fuzz/ (model, cpf, urdf, statechart) for SECONDS, niced, from its
# seed corpus (examples/, tests/corpus, robots/, fsm/, and fuzz/regressions/TARGET) and the
# corpus earlier runs grew (build-fuzz/corpus/TARGET). Findings go to build-fuzz/artifacts/TARGET/;
# the last line says how many inputs were executed.
#
#   scripts/fuzz.sh urdf 600              # ten minutes; extra arguments go to libFuzzer
#   scripts/fuzz.sh --smoke urdf 4        # the test suite's run: regressions, then 4 s
set -euo pipefail
cd "$(dirname "$0")/.."
smoke=0
if [ "${1:-}" = "--smoke" ]; then smoke=1; shift; fi
target="${1:-}"; seconds="${2:-}"
case "$target" in model|cpf|urdf|statechart) ;; *)
  echo "usage: scripts/fuzz.sh [--smoke] model|cpf|urdf|statechart SECONDS [libFuzzer args]" >&2; exit 2 ;;
esac
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "scripts/fuzz.sh: SECONDS must be a whole number" >&2; exit 2; }
shift 2
build="${ITASC_FUZZ_BUILD:-$PWD/build-fuzz}"
bin="$build/fuzz/fuzz_$target"
if [ ! -x "$bin" ]; then
  [ "$smoke" = 1 ] && { echo "scripts/fuzz.sh: $bin is not built (scripts/build.sh fuzz)" >&2; exit 1; }
  scripts/build.sh fuzz
fi

# Seeds, made fresh from the repository every run.
seeds="$build/seeds/$target"
rm -rf "$seeds"; mkdir -p "$seeds"
n=0
seed() { cp "$1" "$seeds/$(printf '%04d' $n)-$(basename "$1")"; n=$((n + 1)); }
case "$target" in
  model)
    # One input per model folder: app.lua, then its other files, each after a "--@@ NAME" line.
    for app in examples/*/app.lua tests/corpus/*/app.lua; do
      dir="$(dirname "$app")"; out="$seeds/$(printf '%04d' $n)-$(basename "$dir").lua"; n=$((n + 1))
      cat "$app" > "$out"
      for f in "$dir"/*; do
        [ -f "$f" ] && [ "$f" != "$app" ] || continue
        case "$f" in *.txt|*.json) continue ;; esac
        printf '\n--@@ %s\n' "$(basename "$f")" >> "$out"; cat "$f" >> "$out"
      done
    done ;;
  cpf) for f in $(find examples tests robots -name '*.cpf' | sort); do seed "$f"; done ;;
  urdf) for f in $(find robots tests examples -name '*.urdf' | sort); do seed "$f"; done ;;
  statechart)
    for f in fsm/*.lua $(find examples -name '*supervisor*.lua' | sort); do seed "$f"; done ;;
esac
regressions="fuzz/regressions/$target"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# -timeout is wall time: 300 s, as a niced run on a shared machine may get no core for long
# (a timeout found so is only a hang when it reproduces un-niced: run the binary on the file).
args=(-timeout=300 -rss_limit_mb=2048 -print_final_stats=1 -dict="fuzz/$target.dict")

if [ "$smoke" = 1 ]; then
  # Every committed finding must now pass, then a short run from the seeds in a throw-away corpus.
  shopt -s nullglob
  found=("$regressions"/*)
  if [ ${#found[@]} -gt 0 ]; then
    "$bin" "${args[@]}" "${found[@]}" > /dev/null 2>&1 || {
      "$bin" "${args[@]}" "${found[@]}" 2>&1 | tail -n 60; exit 1; }
    echo "fuzz_$target: ${#found[@]} regression inputs pass"
  fi
  tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
  "$bin" "${args[@]}" -max_total_time="$seconds" -artifact_prefix="$tmp/" "$tmp" "$seeds" "$@" \
    > "$tmp/log" 2>&1 || { tail -n 60 "$tmp/log"; exit 1; }
  grep -E "^stat::number_of_executed_units" "$tmp/log" || true
  exit 0
fi

corpus="$build/corpus/$target"; artifacts="$build/artifacts/$target"
mkdir -p "$corpus" "$artifacts"
shopt -s nullglob
for f in "$regressions"/*; do cp "$f" "$seeds/"; done
log="$build/fuzz-$target.log"
status=0
nice -n 19 "$bin" "${args[@]}" -max_total_time="$seconds" -artifact_prefix="$artifacts/" \
  "$corpus" "$seeds" "$@" > "$log" 2>&1 || status=$?
tail -n 20 "$log"
execs="$(grep -E "^stat::number_of_executed_units" "$log" | awk '{print $2}')"
echo "fuzz_$target: ${execs:-?} executions in ${seconds} s, exit status $status (log: $log)"
exit "$status"
