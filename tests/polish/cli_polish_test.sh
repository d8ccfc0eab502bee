#!/bin/sh
# `felis optimize --method …` end to end: pso+polish reaches the paper preset's optimum, a saved
# run continues, the hard-constraint preset meets x(T) = x_f, bad input exits 2 naming the path.
set -eu
felis="$1"
sessions="$2"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cp "$sessions/paper.json" "$dir/s.json"
"$felis" optimize "$dir/s.json" --method pso+polish --iterations 100 --seed 2 --threads 2 --json \
  >"$dir/out.json" 2>/dev/null || fail "pso+polish run"
j=$(sed -n 's/^  "J": \([^,]*\),$/\1/p' "$dir/out.json")
awk -v j="$j" 'BEGIN { exit !(j > 34.47 && j <= 34.50) }' || fail "J = $j, expected 34.47 < J <= 34.50"
grep -q '"method": "pso+polish"' "$dir/s.json" || fail "optimizer.method not stored"
grep -q '"polish": {' "$dir/s.json" || fail "result.polish not stored"

# Continue the stored run (no new PSO iterations): it loads, polishes on, and stays at the optimum.
"$felis" optimize "$dir/s.json" --iterations 0 --json >"$dir/again.json" 2>/dev/null ||
  fail "continuing the saved run"
j2=$(sed -n 's/^  "J": \([^,]*\),$/\1/p' "$dir/again.json")
awk -v a="$j" -v b="$j2" 'BEGIN { exit !(b <= a) }' || fail "continuing raised J from $j to $j2"

# Plain polish from the stored controls.
"$felis" optimize "$dir/s.json" --method polish >/dev/null 2>&1 || fail "polish from the controls"

# The hard-constraint preset: the violation reached is reported and tiny.
cp "$sessions/paper-hard-constraint.json" "$dir/h.json"
"$felis" optimize "$dir/h.json" --iterations 60 --json >"$dir/hard.json" 2>/dev/null ||
  fail "hard-constraint run"
v=$(sed -n 's/^ *"constraint_violation": \([^,]*\),$/\1/p' "$dir/hard.json" | head -n 1)
awk -v v="$v" 'BEGIN { exit !(v < 1e-8) }' || fail "constraint violation $v, expected < 1e-8"

# felis study seeds: one CSV row per seed, every seed at the optimum, and the plot when built.
"$felis" study seeds "$sessions/paper.json" --seeds 3..4 --iterations 100 --method pso+polish \
  --out "$dir/study" >"$dir/study.txt" || fail "study seeds"
[ "$(wc -l <"$dir/study/seeds.csv")" -eq 3 ] || fail "seeds.csv should have a header and 2 rows"
awk -F, 'NR > 1 && !($3 > 34.47 && $3 <= 34.50) { bad = 1 } END { exit bad }' \
  "$dir/study/seeds.csv" || fail "a seed missed the optimum: $(cat "$dir/study/seeds.csv")"
if grep -q seeds.png "$dir/study.txt"; then
  [ -s "$dir/study/seeds.png" ] || fail "seeds.png announced but not written"
fi

# felis study penalty: the energy rises with tau towards the hard-constraint optimum's, and the
# terminal error falls; the last row is x(T) = x_f with a tiny violation.
"$felis" study penalty "$sessions/paper.json" --tau 10..1000 --steps 3 --iterations 100 \
  --method pso+polish --out "$dir/study" >/dev/null || fail "study penalty"
[ "$(wc -l <"$dir/study/penalty.csv")" -eq 5 ] || fail "penalty.csv should have 3 rows and x(T) = x_f"
awk -F, 'NR > 2 && ($3 < e || $4 > err) { bad = 1 } NR > 1 { e = $3; err = $4 }
         END { exit bad || !(err < 1e-8) }' "$dir/study/penalty.csv" ||
  fail "no monotone trade-off: $(cat "$dir/study/penalty.csv")"

# felis study duration: one row per flip time and basis; at the paper's T = 2.5 s the spline
# reaches x(T) = x_f.
"$felis" study duration "$sessions/paper.json" --T 2.5..2.5 --steps 1 --iterations 60 \
  --out "$dir/study" >/dev/null || fail "study duration"
[ "$(wc -l <"$dir/study/duration.csv")" -eq 3 ] || fail "duration.csv should have 2 rows"
grep -q '^2.5,spline,[^,]*,[^,]*,[^,]*,[^,]*,true,' "$dir/study/duration.csv" ||
  fail "the spline should reach x_f at T = 2.5 s: $(cat "$dir/study/duration.csv")"

# Bad input: exit code 2 and a message with the JSON path.
set +e
"$felis" study seeds "$sessions/paper.json" --seeds 9..3 >/dev/null 2>&1
[ $? -eq 2 ] || fail "--seeds 9..3 should exit 2"
"$felis" study penalty "$sessions/paper.json" --tau 0..10 >/dev/null 2>&1
[ $? -eq 2 ] || fail "--tau 0..10 should exit 2"
"$felis" study duration "$sessions/paper.json" --T 3..1 >/dev/null 2>&1
[ $? -eq 2 ] || fail "--T 3..1 should exit 2"
"$felis" optimize "$dir/s.json" --method newton >/dev/null 2>&1
[ $? -eq 2 ] || fail "--method newton should exit 2"
sed 's/"method": "pso",/"method": "pso", "polish": {"max_rounds": 0},/' \
  "$sessions/paper.json" >"$dir/bad.json"
"$felis" optimize "$dir/bad.json" --method polish >/dev/null 2>"$dir/err.txt"
[ $? -eq 2 ] || fail "max_rounds 0 should exit 2"
set -e
grep -q '/optimizer/polish/max_rounds' "$dir/err.txt" || fail "the error does not name the path"
echo ok
