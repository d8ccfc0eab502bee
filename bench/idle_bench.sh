#!/bin/sh
# The CPU an idle workbench takes: `felis gui` in a window (under its own Xvfb) and `felis serve`
# with no page, each left alone for SECONDS after it settled; utime + stime from /proc/PID/stat.
#   bench/idle_bench.sh [FELIS] [SECONDS]      (default build/app/felis, 10 s)
set -eu
felis=${1:-build/app/felis}
seconds=${2:-10}
session=$(dirname "$0")/../sessions/paper.json
dir=$(mktemp -d)
trap 'kill $(jobs -p) 2> /dev/null; rm -rf "$dir"' EXIT

ticks() {  # utime + stime of a process, in clock ticks
  awk '{ sub(/.*\) /, ""); print $12 + $13 }' "/proc/$1/stat"
}
measure() {  # NAME PID: the CPU share over $seconds after 3 s to settle
  sleep 3
  before=$(ticks "$2")
  sleep "$seconds"
  after=$(ticks "$2")
  hz=$(getconf CLK_TCK)
  awk -v n="$1" -v a="$after" -v b="$before" -v s="$seconds" -v hz="$hz" \
    'BEGIN { printf "| %s | %.2f %% of a core |\n", n, 100 * (a - b) / hz / s }'
}

echo "| idle for ${seconds} s | CPU |"
echo "|---|---|"
display=:$((90 + $$ % 9))
Xvfb "$display" -screen 0 1280x800x24 -nolisten tcp > /dev/null 2>&1 &
sleep 1
DISPLAY=$display "$felis" gui "$session" --recent "$dir/recent.txt" > "$dir/gui.log" 2>&1 &
gui=$!
measure "felis gui, a window (GLFW under Xvfb)" "$gui"
kill "$gui"
"$felis" serve "$session" --root "$dir" --port 0 > "$dir/serve.log" 2>&1 &
serve=$!
measure "felis serve, no page open" "$serve"
kill "$serve"
