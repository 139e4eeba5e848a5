#!/usr/bin/env bash
# Configures and builds one flavour: `release` (default, build/) or `sanitize` (build-sanitize/, ASan+UBSan).
set -euo pipefail
cd "$(dirname "$0")/.."
flavour="${1:-release}"
case "$flavour" in
  release)  dir=build;          args=(-DCMAKE_BUILD_TYPE=Release) ;;
  # -O1 -g1: the usual sanitizer optimisation and line tables only, to keep CI builds short;
  # developer assertions (no NDEBUG) stay on.
  sanitize) dir=build-sanitize; args=(-DCMAKE_BUILD_TYPE=Sanitize "-DCMAKE_CXX_FLAGS_SANITIZE=-O1 -g1" -DITASC_SANITIZE=ON -DITASC_BUILD_BENCHMARKS=OFF) ;;
  *) echo "usage: scripts/build.sh [release|sanitize]" >&2; exit 2 ;;
esac
jobs="$(nproc)"
# A compiler cache, when the machine has one, shares unchanged objects between flavours and clones.
if command -v ccache >/dev/null; then args+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B "$dir" -G Ninja "${args[@]}" >/dev/null
cmake --build "$dir" -j "$jobs"
