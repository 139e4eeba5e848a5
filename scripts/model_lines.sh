#!/bin/sh
# Counts the model lines of an application, as the DSL paper's Table I does: the non-blank,
# non-comment lines of its own files (Lua models and statecharts, .cpf property files).
#
#   scripts/model_lines.sh examples/02_open_drawer           # a folder: its *.lua and *.cpf
#   scripts/model_lines.sh app.lua itasc.lua tasks.lua       # or the files themselves
#   scripts/model_lines.sh -v examples/02_open_drawer        # one "<lines> <file>" per file too
#
# Prints the total (one number) on the last line. What is not counted:
#   Lua   blank lines, lines holding only a comment (-- ...), block comments (--[[ ... ]]);
#   .cpf  blank lines, XML comments (<!-- ... -->), and <description> lines: the property's
#         documentation, the .cpf's equivalent of a comment.
# A line with code and a trailing comment counts. Plain POSIX sh and awk (no Python: CI's Debian
# may not have it).
set -eu

verbose=0
if [ "${1:-}" = "-v" ]; then
  verbose=1
  shift
fi
if [ $# -eq 0 ]; then
  echo "usage: scripts/model_lines.sh [-v] FOLDER|FILE..." >&2
  exit 2
fi

# The files to count, one per line, sorted (a folder: every *.lua and *.cpf below it).
list() {
  for arg in "$@"; do
    if [ -d "$arg" ]; then
      find "$arg" -type f \( -name '*.lua' -o -name '*.cpf' \) | LC_ALL=C sort
    elif [ -f "$arg" ]; then
      printf '%s\n' "$arg"
    else
      echo "model_lines.sh: no such file or folder: $arg" >&2
      exit 2
    fi
  done
}

files=$(list "$@")
if [ -z "$files" ]; then
  echo "model_lines.sh: no .lua or .cpf file in: $*" >&2
  exit 2
fi

total=0
# File names with newlines are not supported (none of an application's are).
old_ifs=$IFS
IFS='
'
for f in $files; do
  n=$(awk '
    function lua_line(s,    t) {
      if (in_block) {
        if (index(s, close_tag) == 0) return 0
        s = substr(s, index(s, close_tag) + length(close_tag))
        in_block = 0
      }
      t = s
      sub(/^[ \t\r]+/, "", t)
      if (t == "") return 0
      if (substr(t, 1, 2) != "--") return 1
      # A comment line; --[[ or --[==[ opens a block that may go on over the next lines.
      if (match(t, /^--\[=*\[/)) {
        close_tag = "]" substr(t, 4, RLENGTH - 4) "]"
        rest = substr(t, RLENGTH + 1)
        if (index(rest, close_tag) == 0) { in_block = 1; return 0 }
        rest = substr(rest, index(rest, close_tag) + length(close_tag))
        sub(/^[ \t\r]+/, "", rest)
        return rest != "" && substr(rest, 1, 2) != "--"
      }
      return 0
    }
    function xml_line(s,    code, i) {
      code = ""
      while (s != "") {
        if (in_block) {
          i = index(s, "-->")
          if (i == 0) return code_nonblank(code)
          s = substr(s, i + 3)
          in_block = 0
        } else {
          i = index(s, "<!--")
          if (i == 0) { code = code s; break }
          code = code substr(s, 1, i - 1)
          s = substr(s, i + 4)
          in_block = 1
        }
      }
      if (code ~ /^[ \t\r]*<description>.*<\/description>[ \t\r]*$/) return 0
      return code_nonblank(code)
    }
    function code_nonblank(c) { return c !~ /^[ \t\r]*$/ }
    BEGIN { in_block = 0; n = 0 }
    {
      if (FILENAME ~ /\.cpf$/) n += xml_line($0)
      else n += lua_line($0)
    }
    END { print n }
  ' "$f")
  if [ "$verbose" -eq 1 ]; then printf '%s %s\n' "$n" "$f"; fi
  total=$((total + n))
done
IFS=$old_ifs
echo "$total"
