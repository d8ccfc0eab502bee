#!/bin/sh
# The continuation along a study's parameter (issue 15), end to end through `felis study`:
# - penalty, on a flip (Fourier K = 2, T = 5 s) where each tau's own pso+polish run of 100
#   iterations ends far from the optimum: with the continuation J and the energy grow with tau (as
#   they must for optima), no point is worse than its own run, the own run's column equals the
#   study without continuation, and at least one point's best came from a neighbouring tau;
# - duration, 4 flip times with two weak starts each (60 PSO iterations): with the continuation every point reaches
#   x(T) = x_f within 1e-3 of the law E(T) = E(T_a)(T_a/T)^3, each continued best came from a
#   neighbouring T, and without it fewer points are on the law;
# - both: the CSV does not depend on the thread count (the waves apply their winners together).
set -eu
felis="$1"
sessions="$2"
data="$3"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

penalty() {  # out threads extra...
  out=$1 threads=$2
  shift 2
  "$felis" study penalty "$data/fourier-T5.json" --tau 10..10000 --steps 7 --iterations 100 \
    --method pso+polish --threads "$threads" --out "$dir/$out" "$@" >"$dir/$out.txt" 2>&1 ||
    fail "penalty $out: $(cat "$dir/$out.txt")"
}
penalty pen2 2
penalty pen1 1
penalty pen-off 2 --no-continuation
csv="$dir/pen2/penalty.csv"
cmp -s "$csv" "$dir/pen1/penalty.csv" || fail "penalty: the CSV depends on the thread count"
# Rows of tau (the last row is the x(T) = x_f optimum, tau = inf).
awk -F, 'NR > 1 && $1 != "inf" {
           if (n > 0 && ($2 < j || $3 < e)) { print "J or energy falls at tau " $1; bad = 1 }
           if ($2 > $7) { print "worse than its own run at tau " $1; bad = 1 }
           if ($6 > 0) continued++
           j = $2; e = $3; n++
         }
         END { if (n != 7) { print n " rows"; bad = 1 }
               if (continued == 0) { print "no best came from a neighbour"; bad = 1 }
               exit bad }' "$csv" || fail "penalty: $(cat "$csv")"
cut -d, -f7 "$csv" >"$dir/own.txt"
cut -d, -f2 "$dir/pen-off/penalty.csv" >"$dir/off.txt"
sed -n '2,8p' "$dir/own.txt" >"$dir/own7.txt"
sed -n '2,8p' "$dir/off.txt" >"$dir/off7.txt"
cmp -s "$dir/own7.txt" "$dir/off7.txt" ||
  fail "penalty: the own runs' J differ from the study without continuation"
grep -q "as tau grows: J never falls, energy never falls" "$dir/pen2.txt" ||
  fail "penalty: the report does not say J and the energy grow: $(cat "$dir/pen2.txt")"

duration() {  # out threads extra...
  out=$1 threads=$2
  shift 2
  "$felis" study duration "$sessions/paper.json" --T 2.5..4 --steps 4 --starts 2 \
    --iterations 60 --threads "$threads" --out "$dir/$out" "$@" >"$dir/$out.txt" 2>&1 ||
    fail "duration $out: $(cat "$dir/$out.txt")"
}
duration dur2 2
duration dur1 1
duration dur-off 2 --no-continuation
csv="$dir/dur2/duration.csv"
cmp -s "$csv" "$dir/dur1/duration.csv" || fail "duration: the CSV depends on the thread count"
awk -F, 'NR > 1 {
           n++
           if ($7 != "true" || $18 > 1e-3) { print "off the law: " $0; bad = 1 }
           if ($14 > 0) {
             continued++
             d = $14 - $1; if (d < 0) d = -d
             if (d < 0.49 || d > 0.51) { print "continued from a T that is no neighbour: " $0; bad = 1 }
           }
         }
         END { if (n != 8) { print n " rows"; bad = 1 }
               if (continued == 0) { print "no best came from a neighbour"; bad = 1 }
               exit bad }' "$csv" || fail "duration: $(cat "$csv")"
on=$(awk -F, 'NR > 1 && $7 == "true" && $18 <= 1e-3' "$dir/dur-off/duration.csv" | wc -l)
[ "$on" -lt 8 ] || fail "duration: without the continuation every point is on the law already"
echo "study continuation: ok ($on of 8 duration points on the law without it)"
