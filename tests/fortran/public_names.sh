#!/usr/bin/env bash
# Prints, one per line and lower-cased, every name a Fortran module source file
# makes public: `public :: a, b` statements and `..., public :: a = 1, b` entity
# declarations (with & continuations). Usage: public_names.sh FILE...
set -euo pipefail
awk '
  function flush(text,   n, parts, i, name) {
    sub(/^[^:]*::/, "", text)
    n = split(text, parts, ",")
    for (i = 1; i <= n; i++) {
      name = parts[i]
      sub(/=.*/, "", name)
      gsub(/[ \t&]/, "", name)
      if (name != "") print tolower(name)
    }
  }
  {
    line = $0
    sub(/!.*/, "", line)
  }
  cont { buf = buf " " line; if (line !~ /&[ \t]*$/) { flush(buf); cont = 0 }; next }
  tolower(line) ~ /^[ \t]*public[ \t]*::/ || tolower(line) ~ /,[ \t]*public[ \t]*(,[^:]*)?::/ {
    buf = line
    if (line ~ /&[ \t]*$/) { cont = 1 } else { flush(buf) }
  }
' "$@"
