#!/bin/sh
# Commands that draw nothing load no GL library (issue 14), read from what the dynamic loader itself
# reports loading (LD_DEBUG=files: every object it maps, needed or dlopened, with its path), so the
# test sees the running command and not a guess from ldd. Then: `render` loads the draw library
# beside felis and writes a PNG; and a missing, broken or stale draw library is a clear message and
# exit 1, with nothing written and no crash.
# Usage: startup_libraries_test.sh FELIS SESSIONS_DIR HAS_UI(0|1) [STALE_LIBRARY]
set -u
felis=$1
sessions=$2
has_ui=$3
stale=${4:-}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# The GL stack: glvnd (libGL, libGLX, libGLdispatch, libEGL), Mesa (libglapi, libgallium, libOSMesa,
# and the libLLVM its llvmpipe needs), GLFW and the X11 client library it brings.
gl='lib(GL[A-Za-z]*|EGL|glapi|gallium[-.0-9A-Za-z]*|OSMesa|LLVM[-.0-9]*|glfw|X11)\.so'

# traced NAME CMD...: runs CMD with the loader's trace in $out/NAME.ld.*; prints the exit code.
traced() {
  name=$1
  shift
  LD_DEBUG=files LD_DEBUG_OUTPUT="$out/$name.ld" "$@" >"$out/$name.out" 2>"$out/$name.err"
  echo $?
}
# The objects the loader mapped for run NAME, one a line.
loaded() { cat "$out/$1".ld.* 2>/dev/null | sed -n 's/.*file=\([^ ]*\) .*/\1/p' | sort -u; }

expect_no_gl() {
  name=$1
  shift
  rc=$(traced "$name" "$@")
  [ "$rc" -eq 0 ] || fail "$name: exit code $rc: $(head -c 300 "$out/$name.err")"
  # The trace is there (LD_DEBUG was honoured): it names libc.
  loaded "$name" | grep -q 'libc\.so' || fail "$name: no loader trace (LD_DEBUG ignored?)"
  found=$(loaded "$name" | grep -E "$gl")
  [ -z "$found" ] || fail "$name loaded GL libraries: $(echo $found)"
  loaded "$name" | grep -q 'felis_draw' && fail "$name loaded the draw library"
}

s=$sessions/paper.json
expect_no_gl version "$felis" --version
expect_no_gl help "$felis" render --help
expect_no_gl parameters "$felis" parameters
expect_no_gl validate "$felis" validate "$s"
expect_no_gl simulate "$felis" simulate "$s" --json
expect_no_gl optimize "$felis" optimize "$s" --iterations 20 -o "$out/optimized.json"
expect_no_gl jobs "$felis" study seeds "$s" --seeds 1..2 --emit-jobs "$out/jobs"

if [ "$has_ui" = 1 ]; then
  rc=$(traced render "$felis" render "$s" -o "$out/paper.png" --size 320x200 --backend headless)
  [ "$rc" -eq 0 ] || fail "render: exit code $rc: $(head -c 300 "$out/render.err")"
  draw=$(dirname "$felis")/libfelis_draw.so
  loaded render | grep -qx "$draw" || fail "render did not load $draw: $(loaded render | tr '\n' ' ')"
  loaded render | grep -q 'libOSMesa\.so' || fail "render (headless) did not load OSMesa"
  [ "$(od -An -c -N4 "$out/paper.png" 2>/dev/null | tr -d ' ')" = "211PNG" ] ||
    fail "render wrote no PNG"

  # Without the library beside it, felis still answers what needs no drawing, and `render` says
  # what is missing, exits 1 and writes nothing.
  mkdir -p "$out/bare"
  cp "$felis" "$out/bare/felis"
  "$out/bare/felis" --version >/dev/null 2>&1 || fail "felis without its draw library: --version failed"
  library_error() {  # name dir: render through the felis in dir, expecting exit 1 and a message
    "$2/felis" render "$s" -o "$2/x.png" --backend headless >/dev/null 2>"$out/$1.err"
    rc=$?
    [ "$rc" -eq 1 ] || fail "$1 draw library: exit code $rc, expected 1: $(cat "$out/$1.err")"
    grep -q "^felis: error: .*draw library $2/libfelis_draw.so" "$out/$1.err" ||
      fail "$1 draw library: the message does not name it: $(cat "$out/$1.err")"
    [ -e "$2/x.png" ] && fail "$1 draw library: a PNG was written"
  }
  library_error missing "$out/bare"
  grep -q "is missing" "$out/missing.err" || fail "missing library: not said: $(cat "$out/missing.err")"
  # A file that is no shared library.
  mkdir -p "$out/broken"
  cp "$felis" "$out/broken/felis"
  echo "not a library" >"$out/broken/libfelis_draw.so"
  library_error broken "$out/broken"
  grep -q "cannot load" "$out/broken.err" || fail "broken library: not said: $(cat "$out/broken.err")"
  # A library of another build (its interface version and felis version differ).
  if [ -n "$stale" ]; then
    mkdir -p "$out/stale"
    cp "$felis" "$out/stale/felis"
    cp "$stale" "$out/stale/libfelis_draw.so"
    library_error stale "$out/stale"
    grep -q "is from another build of felis" "$out/stale.err" ||
      fail "stale library: not said: $(cat "$out/stale.err")"
    # A study checks for the library before it runs its points, not after.
    cp -r "$out/bare" "$out/bare-study"
    "$out/bare-study/felis" study seeds "$s" --seeds 1..1 --iterations 1 --out "$out/bare-study/o" \
      >/dev/null 2>"$out/study.err"
    rc=$?
    [ "$rc" -eq 1 ] || fail "study without the draw library: exit code $rc, expected 1"
    grep -q "is missing" "$out/study.err" || fail "study without the draw library: $(cat "$out/study.err")"
    grep -q "point" "$out/study.err" && fail "study without the draw library ran its points first"
    [ -e "$out/bare-study/o" ] && fail "study without the draw library left its --out folder"
  fi
fi

[ $failures -eq 0 ] && echo "startup libraries: ok"
[ $failures -eq 0 ]
