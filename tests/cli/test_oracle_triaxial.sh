#!/bin/sh
# crumble oracle's triaxial case: the export writes eight specimens (seed_1 ... seed_8, each a
# scene importing its balls.csv and bonds.csv); crumble's runs of them, two at a time, are
# judged PASS on their means (the expected values are those means: a golden check of the
# build); the same runs written as another code's trace.csv files pass too; spoilt traces fail:
# q 1.5 times as large fails the four q quantities and nothing else, traces ending at 5% axial
# strain or with rows 2e-3 apart fail every quantity of shearing, and seven traces of eight
# are refused naming the missing one. Every run is a few minutes of one core.
# Usage: test_oracle_triaxial.sh CRUMBLE WORKDIR
set -u
crumble=$1
work=$2
c=triaxial_small
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

"$crumble" oracle export "$c" "$work" > "$work/export.log" || fail "export failed: $(cat "$work/export.log")"
d="$work/$c"
[ -f "$d/expected.json" ] && [ ! -e "$d/scene.toml" ] || fail "expected.json, and no scene.toml of its own, in $d"
runs() {  # runs K...: crumble run in each seed_K folder, in the background
  for k in "$@"; do
    (cd "$d/seed_$k" && "$crumble" run scene.toml --out out > run.log 2>&1 || echo "seed_$k" >> "$work/failed") &
  done
  wait
}
runs 1 2; runs 3 4; runs 5 6; runs 7 8
[ ! -e "$work/failed" ] || fail "crumble run failed in $(cat "$work/failed")"
"$crumble" oracle judge "$c" "$d" > "$work/judge.log"; code=$?
[ "$code" = 0 ] && grep -q "9 of 9 quantities pass" "$work/judge.log" || fail "crumble's runs judged $code: $(cat "$work/judge.log")"

# The runs as trace.csv files (the layout of docs/ORACLE.md), in a copy of the case folder.
t="$work/trace"
for k in 1 2 3 4 5 6 7 8; do
  mkdir -p "$t/seed_$k"
  bonds=$(($(wc -l < "$d/seed_$k/bonds.csv") - 1))
  awk -F, -v bonds="$bonds" '
    NR == 1 { for (k = 1; k <= NF; ++k) col[$k] = k; print "stage,axial_strain,volumetric_strain,q,bonds_broken"; next }
    { printf "%d,%s,%s,%s,%d\n", $col["stage"] == "shear", $col["axial_strain"], $col["volumetric_strain"], $col["q"],
             bonds - $col["bonds_intact"] }' "$d/seed_$k/out/history.csv" > "$t/seed_$k/trace.csv"
done
"$crumble" oracle judge "$c" "$t" > "$t/judge.log"; code=$?
[ "$code" = 0 ] && grep -q "^read: .*trace.csv" "$t/judge.log" || fail "the runs as trace.csv judged $code: $(cat "$t/judge.log")"

spoil() {  # spoil NAME AWK-PROGRAM: every trace through the program, judged into $work/NAME/judge.log (exit 1)
  for k in 1 2 3 4 5 6 7 8; do
    mkdir -p "$work/$1/seed_$k"
    awk -F, "$2" "$t/seed_$k/trace.csv" > "$work/$1/seed_$k/trace.csv"
  done
  "$crumble" oracle judge "$c" "$work/$1" > "$work/$1/judge.log"; code=$?
  [ "$code" = 1 ] || fail "$1: judged $code: $(cat "$work/$1/judge.log")"
}
spoil q_high 'BEGIN { OFS = "," } NR > 1 { $4 = $4 * 1.5 } { print }'
[ "$(grep -c '^\(q_at\|mean_q\).* FAIL' "$work/q_high/judge.log")" = 4 ] &&
  [ "$(grep -c ' PASS ' "$work/q_high/judge.log")" = 5 ] || fail "q 1.5 times: $(cat "$work/q_high/judge.log")"
spoil short 'NR == 1 || $1 == 0 || $2 <= 0.05'
[ "$(grep -c ' FAIL ' "$work/short/judge.log")" = 8 ] || fail "traces ending at 5%: $(cat "$work/short/judge.log")"
spoil sparse 'NR == 1 || $1 == 0 || NR % 20 == 0'
[ "$(grep -c ' FAIL ' "$work/sparse/judge.log")" = 8 ] || fail "rows 2e-3 apart: $(cat "$work/sparse/judge.log")"
rm "$t/seed_8/trace.csv"
"$crumble" oracle judge "$c" "$t" > "$work/out" 2>&1; code=$?
[ "$code" = 2 ] && grep -q "seed_8/out/history.csv" "$work/out" || fail "seven traces of eight: exit $code: $(cat "$work/out")"
echo "ok: 8 specimens run and judged on their means, as trace.csv too; spoilt traces fail"
