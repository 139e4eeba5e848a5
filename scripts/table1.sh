#!/bin/sh
# The DSL paper's Table I beside ours: for each application, our model lines (counted by
# scripts/model_lines.sh: non-blank, non-comment lines of the application's Lua, statechart and
# .cpf files), the paper's DSL model lines and hand-written lines, and the ratios.
#
#   scripts/table1.sh            # the table, as the README shows it
#
# The paper (Vanthienen et al., IROS 2013, Table I) counts two applications; the drawer is ours
# only (the paper gives listings for it, no count). Plain POSIX sh and awk.
set -eu
cd "$(dirname "$0")/.."

# name | folder | paper's DSL lines | paper's hand-written lines ("-": not in the paper)
rows='laser tracing (youBot)|examples/06_youbot_laser_tracing|97|237
comanipulation (PR2)|examples/08_pr2_comanipulation|155|416
drawer opening (PR2)|examples/02_open_drawer|-|-'

printf '%s\n' "$rows" | while IFS='|' read -r name folder dsl hand; do
  if [ -d "$folder" ]; then
    ours=$(sh scripts/model_lines.sh "$folder" | tail -n 1)
  else
    ours=-
  fi
  printf '%s|%s|%s|%s|%s\n' "$name" "$folder" "$ours" "$dsl" "$hand"
done | awk -F'|' '
  function ratio(a, b) { return (a == "-" || b == "-" || b == 0) ? "-" : sprintf("%.2f", a / b) }
  BEGIN {
    print "| application | our model lines | paper: DSL model lines | paper: hand-written lines | paper: DSL / hand-written | ours / paper DSL |"
    print "|---|---|---|---|---|---|"
  }
  { printf "| %s (`%s`) | %s | %s | %s | %s | %s |\n", $1, $2, $3, $4, $5, ratio($4, $5), ratio($3, $4) }
'
