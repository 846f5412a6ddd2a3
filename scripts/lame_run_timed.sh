# Sourced by the Lamé table drivers (scripts/lame_table4_*.sh).
# run_timed DIR LABEL CMD...: skips DIR when DIR/summary.csv exists, else runs
# CMD (stderr appended to DIR/log.txt) under /usr/bin/time; each part's
# "seconds kB" is appended to DIR/time.parts and DIR/time.txt keeps their sum
# and the largest peak (a run resumed from its checkpoint counts all its parts).
# A part killed outright (no time from /usr/bin/time) is counted from its
# start (DIR/time.start) to its last checkpoint, a lower bound, with peak 0.
# A failed run is reported and leaves its part's time; the caller goes on.
run_timed() {
  local d=$1 label=$2
  shift 2
  [ -s "$d/summary.csv" ] && return 0
  mkdir -p "$d"
  if [ -s "$d/time.start" ]; then
    local start last
    start=$(cat "$d/time.start")
    last=$(stat -c %Y "$d/checkpoint.txt" 2>/dev/null || echo "$start")
    echo "$((last > start ? last - start : 0)) 0" >> "$d/time.parts"
  fi
  date +%s > "$d/time.start"
  if /usr/bin/time -o "$d/time.part" -f "%e %M" "$@" 2>> "$d/log.txt"; then
    cat "$d/time.part" >> "$d/time.parts"
    rm -f "$d/time.start"
    awk '{s += $1; if ($2 > m) m = $2} END {print s, m}' "$d/time.parts" > "$d/time.txt"
    echo "$label: $(cat "$d/time.txt") (seconds, peak kB)" >&2
  else
    echo "$label failed (see $d/log.txt)" >&2
    cat "$d/time.part" >> "$d/time.parts" 2>/dev/null || true
    rm -f "$d/time.start"
  fi
}
