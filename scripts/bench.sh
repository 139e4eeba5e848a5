#!/usr/bin/env bash
# The benchmark program: our implementations against their baselines, measured in the same run.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
scripts/build.sh release
exec build/bench/itasc_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true "$@"
