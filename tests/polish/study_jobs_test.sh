#!/bin/sh
# `felis study … --emit-jobs` → GNU parallel → `felis study collect` gives the CSV of the study
# run in-process (every column but the wall time; the runs are deterministic), and collect refuses
# a folder whose jobs have not run, naming the file (exit 2). Skipped (77) without `parallel`.
set -eu
felis="$1"
sessions="$2"
if ! command -v parallel >/dev/null 2>&1; then
  echo "SKIP: GNU parallel is not installed (Debian package parallel)"
  exit 77
fi
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# The CSV without its wall-time column(s).
strip() { cut -d, -f"$2" "$1"; }

round_trip() {  # name csv kept-columns study-args...
  name=$1 csv=$2 cols=$3
  shift 3
  "$felis" study "$@" --threads 2 --out "$dir/$name-inproc" >/dev/null 2>&1 ||
    fail "$name: in-process study"
  "$felis" study "$@" --emit-jobs "$dir/$name.jobs" >"$dir/$name.emit.txt" 2>&1 ||
    fail "$name: --emit-jobs"
  [ -f "$dir/$name.jobs.d/study.json" ] || fail "$name: no study.json"
  n=$(wc -l <"$dir/$name.jobs")
  [ "$n" -ge 1 ] || fail "$name: no job lines"
  grep -q ' optimize .* --json > ' "$dir/$name.jobs" || fail "$name: a job is not felis optimize"
  parallel -j2 <"$dir/$name.jobs" 2>/dev/null || fail "$name: parallel"
  "$felis" study collect "$dir/$name.jobs.d" >"$dir/$name.collect.txt" 2>&1 ||
    fail "$name: collect: $(cat "$dir/$name.collect.txt")"
  strip "$dir/$name-inproc/$csv" "$cols" >"$dir/a.csv"
  strip "$dir/$name.jobs.d/$csv" "$cols" >"$dir/b.csv"
  [ "$(wc -l <"$dir/a.csv")" -ge 2 ] || fail "$name: empty CSV"
  cmp -s "$dir/a.csv" "$dir/b.csv" ||
    fail "$name: collected CSV differs: $(diff "$dir/a.csv" "$dir/b.csv" | head -5)"
  [ -s "$dir/$name.jobs.d/${csv%.csv}.png" ] || fail "$name: no plot from collect"
}

round_trip seeds seeds.csv 1-8 seeds "$sessions/paper.json" --seeds 1..3 --iterations 100 \
  --method pso+polish
[ "$(wc -l <"$dir/seeds.jobs")" -eq 3 ] || fail "seeds: expected 3 jobs"
# Methods side by side: one job per method and seed, the CSV's method column in that order.
round_trip methods seeds.csv 1-8 seeds "$sessions/paper.json" --seeds 1..2 --iterations 60 \
  --method pso+polish,mlsl
[ "$(wc -l <"$dir/methods.jobs")" -eq 4 ] || fail "methods: expected 2 methods x 2 seeds"
[ "$(cut -d, -f1 "$dir/methods.jobs.d/seeds.csv" | tr '\n' ' ')" = \
  "method pso+polish pso+polish mlsl mlsl " ] || fail "methods: method column"
round_trip penalty penalty.csv 1-8 penalty "$sessions/paper.json" --tau 100..1000 --steps 2 \
  --iterations 60
round_trip duration duration.csv 1-18 duration "$sessions/paper.json" --T 2.5..3 --steps 2 \
  --starts 2 --iterations 60
[ "$(wc -l <"$dir/duration.jobs")" -eq 8 ] || fail "duration: expected 2 times x 2 bases x 2 starts"
grep -q "continuation along T: [1-9]" "$dir/duration.collect.txt" ||
  fail "duration: collect ran no continuation: $(cat "$dir/duration.collect.txt")"
awk -F, 'NR > 1 && ($10 != 2 || $9 < 0 || $9 > $10 || ($7 == "true") != ($9 > 0)) { bad = 1 }
         END { exit bad }' "$dir/duration.jobs.d/duration.csv" ||
  fail "duration: starts columns: $(cat "$dir/duration.jobs.d/duration.csv")"
# The best of 2 starts is no worse than the first start alone (seed 1) wherever that one reached.
"$felis" study duration "$sessions/paper.json" --T 2.5 --steps 1 --starts 1 --iterations 60 \
  --threads 2 --out "$dir/one-start" >/dev/null 2>&1 || fail "duration, one start"
paste -d, "$dir/one-start/duration.csv" "$dir/duration-inproc/duration.csv" |
  awk -F, 'NR > 1 && $7 == "true" && !($25 == "true" && $22 <= $4) { bad = 1 } END { exit bad }' ||
  fail "duration: the best of 2 starts is worse than its first start"

# A job that has not run: collect names its result and exits 2.
"$felis" study seeds "$sessions/paper.json" --seeds 1..2 --emit-jobs "$dir/pending.jobs" \
  >/dev/null 2>&1 || fail "emit pending"
set +e
"$felis" study collect "$dir/pending.jobs.d" >"$dir/pending.txt" 2>&1
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "collect of jobs not run: exit $rc, expected 2"
grep -q "point-0000.out.json" "$dir/pending.txt" || fail "collect did not name the missing file"
set +e
"$felis" study collect "$dir" >"$dir/nomanifest.txt" 2>&1
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "collect of a folder without study.json: exit $rc, expected 2"
echo "study jobs round trip: ok"
