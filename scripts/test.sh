#!/usr/bin/env bash
# Every test: set up, build the release and the sanitizer (address+undefined) flavours, run both
# suites, then the fuzz targets' smoke runs (their regression inputs and a few seconds each).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
jobs="$(nproc)"
for flavour in release sanitize fuzz; do
  scripts/build.sh "$flavour"
done
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build --output-on-failure -j "$jobs"
ctest --test-dir build-sanitize --output-on-failure -j "$jobs"
ctest --test-dir build-fuzz --output-on-failure -j "$jobs"
echo "itasc: all tests passed (release, sanitize and the fuzz smoke runs)"
