#!/usr/bin/env bash
# examples/04_embed against the installed package runs the drawer to its end, and its joint
# trajectory equals the log of the installed `itasc run` of the same model to 1e-12 (issue 11).
#   embed_equals_run.sh <consume.sh> <prefix> <bindir> <example-dir> <work> <app.lua>
set -euo pipefail
consume="$1" prefix="$2" bindir="$3" example="$4" work="$5" app="$6"
"$consume" cmake "$prefix" "$example" "$work" "$app" "$work/embed.csv"
"$bindir/itasc" run "$app" --quiet --log "$work/run.csv"
# Columns by name (time, q[robot.joint]...); rows by number: the state after start, then cycles.
awk -F, '
  FNR == 1 { file++; for (i = 1; i <= NF; i++) { name[file, i] = $i; col[file, $i] = i }; next }
  file == 1 { for (i = 1; i <= NF; i++) run[FNR, i] = $i; run_rows = FNR - 1; next }
  {
    embed_rows = FNR - 1
    for (i = 1; i <= NF; i++) {
      c = col[1, name[2, i]]
      if (c == "") { missing = name[2, i]; exit 1 }
      d = $i - run[FNR, c]; if (d < 0) d = -d
      if (d > worst) { worst = d; at = " (" name[2, i] ", row " embed_rows ")" }
    }
  }
  END {
    if (missing != "") { print "no column " missing " in the itasc run log"; exit 1 }
    printf "%d rows (itasc run: %d), largest difference %.3g%s\n", embed_rows, run_rows, worst, at
    exit !(embed_rows == run_rows && embed_rows > 1000 && worst <= 1e-12)
  }' "$work/run.csv" "$work/embed.csv"
