#!/usr/bin/env bash
# Configures and builds one flavour: `release` (default, build/), `sanitize` (build-sanitize/,
# ASan+UBSan) or `fuzz` (build-fuzz/, the libFuzzer targets of fuzz/ with clang).
set -euo pipefail
cd "$(dirname "$0")/.."
flavour="${1:-release}"
case "$flavour" in
  release)  dir=build;          args=(-DCMAKE_BUILD_TYPE=Release) ;;
  # -O1 -g1: the usual sanitizer optimisation and line tables only, to keep CI builds short;
  # developer assertions (no NDEBUG) stay on.
  sanitize) dir=build-sanitize; args=(-DCMAKE_BUILD_TYPE=Sanitize "-DCMAKE_CXX_FLAGS_SANITIZE=-O1 -g1" -DITASC_SANITIZE=ON -DITASC_BUILD_BENCHMARKS=OFF) ;;
  # libFuzzer targets (fuzz/), clang with ASan/UBSan; built and tested by scripts/test.sh.
  fuzz)     dir=build-fuzz;     args=(-DCMAKE_BUILD_TYPE=Fuzz "-DCMAKE_CXX_FLAGS_FUZZ=-O1 -g1" -DCMAKE_CXX_COMPILER=clang++ -DITASC_FUZZ=ON -DITASC_BUILD_TESTS=OFF -DITASC_BUILD_BENCHMARKS=OFF) ;;
  *) echo "usage: scripts/build.sh [release|sanitize|fuzz]" >&2; exit 2 ;;
esac
jobs="$(nproc)"
# A compiler cache, when the machine has one, shares unchanged objects between flavours and clones.
if command -v ccache >/dev/null; then args+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B "$dir" -G Ninja "${args[@]}" >/dev/null
if [ "$flavour" = fuzz ]; then
  cmake --build "$dir" -j "$jobs" --target fuzz  # only the targets and the libraries they need
else
  cmake --build "$dir" -j "$jobs"
fi
