#!/usr/bin/env bash
# Soak: the workbench headless, optimising and re-rendering under a script for a while, with the
# resident memory sampled at the start and the end (issue 6). Prints one line per sample and a
# summary; exits 1 when the RSS grew by more than LIMIT_MB between the first and the last sample.
#   scripts/soak.sh [FELIS] [SECONDS] [LIMIT_MB]     (defaults: build/app/felis 600 64)
set -euo pipefail
felis=${1:-build/app/felis}
seconds=${2:-600}
limit_mb=${3:-64}
if [[ ! -x "$felis" ]]; then
  echo "soak: $felis is not an executable felis (build it first, or pass its path)" >&2
  exit 2
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/felis-soak-XXXXXX")
trap 'rm -rf "$work"' EXIT

# One cycle: restart the optimiser, let it run, redraw, snapshot the dashboard. Enough cycles for
# the requested time (a cycle takes well under a second); the player stops when killed at the end.
{
  echo '['
  for ((k = 0; k < seconds * 20; ++k)); do
    echo '{"click": "Optimise"}, {"wait_iterations": 50}, {"frames": 3},'
    echo '{"click": "Stop"}, {"wait": "idle"}, {"snapshot": "frame.png"},'
  done
  echo '{"frames": 1}]'
} > "$work/script.json"

"$felis" gui --headless --script "$work/script.json" --out "$work/out" >"$work/log" 2>&1 &
pid=$!
rss_mb() { awk '/^VmRSS/ {printf "%.1f", $2 / 1024}' "/proc/$pid/status" 2>/dev/null || echo 0; }
sleep 5 # past start-up: fonts, GL context, first frames
first=$(rss_mb)
echo "soak: t=5 s rss=${first} MB"
for ((t = 5; t < seconds; t += 30)); do
  sleep 30
  kill -0 "$pid" 2>/dev/null || { echo "soak: felis ended early:" >&2; tail -5 "$work/log" >&2; exit 1; }
  echo "soak: t=$((t + 30)) s rss=$(rss_mb) MB"
done
last=$(rss_mb)
kill "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
frames=$(grep -c . "$work/log" || true)
echo "soak: ${seconds} s, rss ${first} MB at the start, ${last} MB at the end (log: ${frames} lines)"
awk -v a="$first" -v b="$last" -v l="$limit_mb" 'BEGIN { exit (b - a > l) ? 1 : 0 }' || {
  echo "soak: memory grew by more than ${limit_mb} MB" >&2
  exit 1
}
