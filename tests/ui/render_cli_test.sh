#!/bin/sh
# `felis render` end to end: a PNG of the requested size, identical bytes from two processes,
# frames of an animation, and exit code 2 with a message for every kind of bad input.
# Usage: render_cli_test.sh FELIS SESSIONS_DIR
set -u
felis=$1
sessions=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# PNG width and height from the IHDR chunk (bytes 16..23, big endian).
png_size() { od -An -tu1 -j16 -N8 "$1" | awk '{ printf "%dx%d", $1*16777216+$2*65536+$3*256+$4, $5*16777216+$6*65536+$7*256+$8 }'; }

"$felis" render "$sessions/paper-replay.json" -o "$out/a.png" --size 640x400 --backend headless \
  >"$out/stdout" 2>"$out/stderr" || fail "render exited with $?: $(cat "$out/stderr")"
grep -q "wrote $out/a.png" "$out/stdout" || fail "no 'wrote' line: $(cat "$out/stdout")"
grep -q "headless" "$out/stderr" || fail "the backend choice is not reported: $(cat "$out/stderr")"
[ "$(png_size "$out/a.png")" = "640x400" ] || fail "size is $(png_size "$out/a.png"), not 640x400"
"$felis" render "$sessions/paper-replay.json" -o "$out/b.png" --size 640x400 --backend headless \
  >/dev/null 2>&1 || fail "second render failed"
cmp -s "$out/a.png" "$out/b.png" || fail "two renders of the same session differ"
ls "$out"/.a.png* >/dev/null 2>&1 && fail "a temporary file was left behind"

"$felis" render "$sessions/paper-replay.json" -o "$out/frames" --animate --fps 2 --view robot \
  --size 160x120 --backend headless >/dev/null 2>&1 || fail "animation failed"
[ "$(ls "$out/frames" | wc -l)" = "6" ] || fail "expected 6 frames, got $(ls "$out/frames" | wc -l)"

if command -v ffmpeg >/dev/null 2>&1; then
  "$felis" render "$sessions/paper-replay.json" -o "$out/flip.gif" --animate --fps 2 --view robot \
    --size 160x120 --backend headless >/dev/null 2>&1 || fail "GIF animation failed"
  [ "$(head -c 4 "$out/flip.gif")" = "GIF8" ] || fail "flip.gif is not a GIF"
  ls "$out"/.flip.gif* >/dev/null 2>&1 && fail "a temporary GIF was left behind"
else
  echo "ffmpeg is missing: GIF output not checked"
fi
# Without ffmpeg on PATH a GIF is refused with a message (exit 2), nothing is written.
PATH=/nonexistent "$felis" render "$sessions/paper-replay.json" -o "$out/none.gif" --animate \
  --backend headless >/dev/null 2>"$out/err"
[ $? -eq 2 ] || fail "GIF without ffmpeg: exit code is not 2"
grep -q ffmpeg "$out/err" || fail "GIF without ffmpeg: the message does not name ffmpeg"
[ -e "$out/none.gif" ] && fail "GIF without ffmpeg left a file"

expect_bad() {
  name=$1
  shift
  "$felis" render "$@" >/dev/null 2>"$out/err"
  rc=$?
  [ $rc -eq 2 ] || fail "$name: exit code $rc, expected 2"
  grep -q "error" "$out/err" || fail "$name: no error message"
}
s="$sessions/paper-replay.json"
expect_bad "bad size" "$s" -o "$out/x.png" --size 10x10000
expect_bad "size not WxH" "$s" -o "$out/x.png" --size big
expect_bad "time after T" "$s" -o "$out/x.png" --time 3
expect_bad "negative time" "$s" -o "$out/x.png" --time -1
expect_bad "unknown view" "$s" -o "$out/x.png" --view fig9
expect_bad "one ghost" "$s" -o "$out/x.png" --ghosts 1
expect_bad "not a png" "$s" -o "$out/x.jpg"
expect_bad "missing folder" "$s" -o "$out/no/such/x.png"
expect_bad "unknown backend" "$s" -o "$out/x.png" --backend gpu
expect_bad "zero fps" "$s" -o "$out/f" --animate --fps 0
expect_bad "missing session" "$out/none.json" -o "$out/x.png"
printf '{"format": "felis-session", "version": 1, "problem": {"T": -1}}' >"$out/bad.json"
expect_bad "invalid session" "$out/bad.json" -o "$out/x.png"
[ -e "$out/x.png" ] && fail "a failed render left $out/x.png"

# A 400,000-iteration history (issue 16): the plots crashed (SIGSEGV) past ~300,000 samples and
# drew wrong past 32,768. Every view that draws it renders, animated too, and the workbench opens
# it headless. The session is this one with a result whose history falls from 3060 towards 60.
long="$out/long.json"
{
  sed '$ d' "$s"  # all but the closing brace
  printf ',\n  "result": {"J": 64.8, "energy": 70.0, "terminal_error": [0, 0, 0, 0, 0, 0, 0, 0, 0],\n'
  printf '    "xT": [0, 0, 0, 0, 0, 0, 0, 0, 0], "iterations": 400000, "history": ['
  LC_ALL=C awk 'BEGIN { for (i = 0; i <= 400000; ++i) printf "%s%.6f", (i ? ", " : ""), 60 + 3000 / (1 + i / 50) }'
  printf ']}\n}\n'
} >"$long"
for view in convergence dashboard; do
  "$felis" render "$long" -o "$out/long-$view.png" --view "$view" --size 640x400 --backend headless \
    >/dev/null 2>"$out/err" || fail "400,000 iterations, $view view: exit $?: $(cat "$out/err")"
  [ "$(png_size "$out/long-$view.png")" = "640x400" ] || fail "400,000 iterations, $view: no PNG"
done
"$felis" render "$long" -o "$out/long-frames" --animate --fps 1 --size 320x200 --backend headless \
  >/dev/null 2>"$out/err" || fail "400,000 iterations, animation: exit $?: $(cat "$out/err")"
printf '[{"frames": 2}]' >"$out/frames.json"
"$felis" gui --headless "$long" --script "$out/frames.json" --out "$out/gui" --size 800x600 \
  >/dev/null 2>"$out/err" || fail "400,000 iterations, workbench: exit $?: $(cat "$out/err")"

[ $failures -eq 0 ] && echo "all render CLI checks passed"
exit $failures
