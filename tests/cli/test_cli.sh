#!/bin/sh
# CLI contract: clear errors with non-zero exits, `check` prints the plan, a SIGTERM
# stops a run cleanly (exit 130) with complete rows and a summary.
#   test_cli.sh SOURCE_DIR CRUMBLE_BINARY WORK_DIR
set -u
src=$1; crumble=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

# A missing scene file: exit 2, the message names the file.
"$crumble" check "$work/nosuch.toml" > "$work/out" 2>&1; code=$?
[ $code -eq 2 ] || fail "missing file gave exit $code"
grep -q "nosuch.toml" "$work/out" || fail "missing file message does not name it"

# A bad --set value: exit 2, the message names --set and the key.
"$crumble" check "$src/scenes/two_ball_impact.toml" --set run.dt=-1 > "$work/out" 2>&1; code=$?
[ $code -eq 2 ] || fail "bad --set gave exit $code"
grep -q "run.dt" "$work/out" || fail "bad --set message does not name the key"

# An output folder that cannot be made (as root too: /proc takes no new folders): exit 2,
# the message names the folder, nothing is run.
"$crumble" run "$src/scenes/two_ball_impact.toml" --out /proc/crumble-cannot > "$work/out" 2>&1; code=$?
[ $code -eq 2 ] || fail "unwritable output folder gave exit $code"
grep -q "/proc/crumble-cannot" "$work/out" || fail "unwritable folder message does not name it"

# check on the paper scene prints its counts: 28,662 balls (562 x 51).
"$crumble" check "$src/scenes/paper_triaxial.toml" > "$work/out" 2>&1 || fail "check paper_triaxial failed"
grep -q "^balls *28662" "$work/out" || fail "paper scene does not have 28662 balls"

# The two-ball scene runs and writes every file.
"$crumble" run "$src/scenes/two_ball_impact.toml" --out "$work/impact" > "$work/out" 2>&1 || fail "two_ball_impact run failed"
for f in history.csv summary.json final.csv breaks.csv psd.csv; do
  [ -s "$work/impact/$f" ] || fail "run did not write $f"
done
[ "$(wc -l < "$work/impact/final.csv")" -eq 3 ] || fail "final.csv should have a header and 2 balls"

# The ledger off ([output] energy = false): the energy columns are empty and the summary says
# null rather than a number that was never computed.
"$crumble" run "$src/scenes/two_ball_impact.toml" --out "$work/noenergy" --set output.energy=false > "$work/out" 2>&1 || fail "run with the ledger off failed"
grep -q '"energy_residual": null' "$work/noenergy/summary.json" || fail "summary gives a residual with the ledger off"
awk -F, 'NR > 1 && $16 != "" { bad = 1 } END { exit bad }' "$work/noenergy/history.csv" || fail "E_boundary written with the ledger off"

# SIGTERM part-way: exit 130, summary says interrupted, every history row complete (27 fields).
"$crumble" run "$src/scenes/small_triaxial.toml" --out "$work/sig" > "$work/sig.log" 2>&1 &
pid=$!
sleep 3
kill -TERM $pid
wait $pid; code=$?
[ $code -eq 130 ] || fail "SIGTERM gave exit $code"
grep -q '"status": "interrupted' "$work/sig/summary.json" || fail "summary does not say interrupted"
awk -F, 'NR > 1 && NF != 27 { bad = 1 } END { exit bad }' "$work/sig/history.csv" || fail "incomplete history row"
# Disk full part-way (/dev/full answers every write with ENOSPC): the first checkpoint cannot be
# written, the run stops with exit 4 and a message naming the file, and the rows written before
# stay complete and the summary says why it failed.
mkdir -p "$work/full"
ln -s /dev/full "$work/full/checkpoint.bin.tmp"
"$crumble" run "$src/scenes/small_triaxial.toml" --out "$work/full" --set output.checkpoint_every=1000 > "$work/full.log" 2>&1; code=$?
[ $code -eq 4 ] || fail "disk full gave exit $code"
grep -q "checkpoint.bin.tmp.*No space left" "$work/full.log" || fail "disk-full message does not name the file and the cause"
grep -q '"status": "failed: cannot write' "$work/full/summary.json" || fail "summary does not say the write failed"
[ "$(wc -l < "$work/full/history.csv")" -eq 3 ] || fail "history should hold its header and the rows of steps 500 and 1000"
awk -F, 'NR > 1 && NF != 27 { bad = 1 } END { exit bad }' "$work/full/history.csv" || fail "incomplete history row after disk full"
echo "cli: all checks passed"
