#!/bin/sh
# `felis gui` in a real window (run under xvfb-run), as a fast typist meets it (issue 22): a click
# on every point of a grid over the whole window — each field, checkbox, radio button, list, menu
# and plot — then modifiers and shortcuts tapped at 1 ms. felis aborted with ImGui's assertion
# "io.KeyMods == GetMergedKeyModFlags()" (exit 134, unsaved work gone) at the first Ctrl+A in a
# text field. Here it must live through all of it and end when asked (exit 0 or 143 for SIGTERM).
# usage: window_taps_test.sh FELIS SESSION
set -u
felis=$1
session=$2
command -v xdotool > /dev/null 2>&1 || { echo "SKIPPED: xdotool is missing (package xdotool)"; exit 77; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cp "$session" "$dir/session.json"
"$felis" gui "$dir/session.json" --recent "$dir/recent.txt" --size 1280x800 > "$dir/log" 2>&1 &
pid=$!
fail() {
  echo "FAIL: $1"
  echo "--- felis gui said:"
  cat "$dir/log"
  kill "$pid" 2> /dev/null
  exit 1
}
window=$(timeout 60 xdotool search --sync --name '^Felis workbench$' | head -n 1)
[ -n "$window" ] || fail "the window did not appear"
xdotool windowfocus --sync "$window" 2> /dev/null
clicks=0
y=40
while [ $y -le 780 ]; do
  x=30
  while [ $x -le 1250 ]; do
    xdotool mousemove --window "$window" $x $y click 1 \
      key --delay 1 ctrl+a shift ctrl alt super ctrl+c ctrl+x ctrl+v ctrl+z ctrl+y shift+Tab \
      Shift_R Control_R ctrl+shift+z Escape Escape > /dev/null 2>&1
    kill -0 "$pid" 2> /dev/null || fail "felis gui died after the click at ($x, $y)"
    clicks=$((clicks + 1))
    x=$((x + 120))
  done
  y=$((y + 45))
done
sleep 1
kill -0 "$pid" 2> /dev/null || fail "felis gui died after the last taps"
grep -q "Assertion" "$dir/log" && fail "an assertion failed"
kill -TERM "$pid"
wait "$pid"
status=$?
[ $status -eq 0 ] || [ $status -eq 143 ] || fail "felis gui ended with status $status"
echo "ok: $clicks clicks, each followed by 16 modifier taps and shortcuts at 1 ms; felis gui lived"
