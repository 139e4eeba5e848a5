#!/usr/bin/env bash
# Every test: set up, build the release and the sanitizer (address+undefined) flavours, run both suites.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
jobs="$(nproc)"
for flavour in release sanitize; do
  scripts/build.sh "$flavour"
done
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build --output-on-failure -j "$jobs"
ctest --test-dir build-sanitize --output-on-failure -j "$jobs"
echo "itasc: all tests passed (release and sanitize)"
