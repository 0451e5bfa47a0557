#!/usr/bin/env bash
# Time from `safetrack sweep` to its first finished case (the journal's first row) for a
# sweep of N cases (issue 22: 1e6 cases took minutes, 1e7 more, silent, on every resume),
# then the same after a resume into the same folder. Stops the sweep after each.
#
#   scripts/sweep_first_case.sh [N] [BIN]     (default: 10000000, target/debug/safetrack)
set -u
n="${1:-10000000}"
bin="${2:-target/debug/safetrack}"
d="$(mktemp -d)"
trap 'rm -rf "$d"' EXIT
printf '[axes]\n"simulation.duration" = [0.02]\n"sensors.seed" = { range = [1, %d] }\n' "$n" >"$d/s.toml"
first_row() {
  local before=$1 start pid
  start=$(date +%s.%N)
  "$bin" --quiet sweep --spec "$d/s.toml" --out "$d/out" --jobs 2 >/dev/null 2>"$d/stderr" &
  pid=$!
  while :; do
    if [ -f "$d/out/journal.jsonl" ] && [ "$(wc -l <"$d/out/journal.jsonl")" -gt "$before" ]; then
      echo "$(echo "$(date +%s.%N) - $start" | bc) s"
      break
    fi
    if ! kill -0 "$pid" 2>/dev/null; then
      echo "ended first: $(cat "$d/stderr")"
      break
    fi
    sleep 0.05
  done
  kill "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
}
echo "sweep of $n cases: first case after $(first_row 1)"
echo "resumed: next case after $(first_row "$(wc -l <"$d/out/journal.jsonl")")"
