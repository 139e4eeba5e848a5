#!/usr/bin/env bash
# The report of the drawer run, opened in headless Chromium; then a 60k-cycle log's report.
# usage: report_test.sh <itasc binary> <source dir> <work dir>
set -euo pipefail
itasc="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
"$itasc" run "$src/examples/02_open_drawer/app.lua" --quiet --log "$work/run.jsonl" --report "$work/run.html"
node "$src/tests/report/browser_test.mjs" "$work/run.html" "$work/run.jsonl" "$work/report.png"
# Long runs stay usable: 60 s at 1 kHz loads in under 2 s.
node "$src/tests/report/long_log.mjs" "$work/run.jsonl" "$work/long.jsonl" 60000
"$itasc" report "$work/long.jsonl" -o "$work/long.html"
node "$src/tests/report/browser_test.mjs" "$work/long.html" "$work/long.jsonl" "" 2000
