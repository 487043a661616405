#!/bin/sh
# Checkpoint and restart for real: a crushing triaxial run killed with SIGKILL twice
# and resumed each time ends with the same state hash as the run that never stopped, and its
# history, breaks, PSD, final state, frame lists and contact network are byte for byte the same (no row lost or
# written twice). A SIGTERM writes a checkpoint that resumes too. Bad resumes are refused.
#   test_resume.sh SOURCE_DIR CRUMBLE_BINARY WORK_DIR
set -u
src=$1; crumble=$2; work=$3
scene="$src/tests/cli/scenes/resume_triaxial.toml"
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
state_hash() { sed -n 's/.*"state_hash": "\([0-9a-f]*\)".*/\1/p' "$1/summary.json"; }

"$crumble" run "$scene" --out "$work/straight" > "$work/straight.log" 2>&1 || fail "straight run failed"
want=$(state_hash "$work/straight")
[ -n "$want" ] || fail "no state hash in the straight run's summary"
# walls.csv has one row per history row, and history's sigma_1 is the mean normal force of the
# two platens (z-, z+) over the box section (Lx = -d(x+) - d(x-), the planes n.x = d), to
# rounding (1e-9 relative: the two files print 17 digits of the same doubles).
paste -d, "$work/straight/history.csv" "$work/straight/walls.csv" | awk -F, '
  NR == 1 { if ($28 != "step" || $43 != "z-_Fn" || $46 != "z+_Fn") bad = "walls.csv header " $28 " " $43 " " $46; next }
  { if ($1 != $28) bad = "row " NR ": step " $1 " against " $28
    s1 = 0.5 * ($43 + $46) / ((-$33 - $30) * (-$39 - $36)); d = s1 - $6; if (d < 0) d = -d
    if (d > 1e-9 * ($6 < 0 ? -$6 : $6) + 1e-6) bad = "row " NR ": sigma_1 " $6 " against " s1 " from walls.csv" }
  END { if (bad != "") { print bad; exit 1 } }' > "$work/walls.check" || fail "walls.csv: $(cat "$work/walls.check")"

# Starts (or resumes) the run in $work/killed, waits until it has written a checkpoint newer
# than the start plus $1 seconds, then kills it with SIGKILL.
run_and_kill() {
  touch "$work/mark"; sleep 1
  if [ -f "$work/killed/checkpoint.bin" ]; then
    "$crumble" run "$scene" --resume "$work/killed" >> "$work/killed.log" 2>&1 &
  else
    "$crumble" run "$scene" --out "$work/killed" >> "$work/killed.log" 2>&1 &
  fi
  pid=$!
  n=0
  until [ "$work/killed/checkpoint.bin" -nt "$work/mark" ]; do
    sleep 0.2; n=$((n + 1))
    [ $n -lt 1500 ] || fail "no checkpoint within 300 s"
    kill -0 $pid 2>/dev/null || fail "the run ended before it could be killed"
  done
  sleep "$1"
  kill -KILL $pid; wait $pid 2>/dev/null
}
run_and_kill 2
run_and_kill 3
"$crumble" run "$scene" --resume "$work/killed" >> "$work/killed.log" 2>&1 || fail "resume failed: $(tail -3 "$work/killed.log")"
[ "$(state_hash "$work/killed")" = "$want" ] || fail "resumed state hash $(state_hash "$work/killed") != $want"
grep -q '"resumed_from_step": [0-9]' "$work/killed/summary.json" || fail "summary does not say where it resumed"
for f in history.csv walls.csv breaks.csv psd.csv final.csv frames.pvd walls.pvd contacts.pvd; do
  cmp -s "$work/straight/$f" "$work/killed/$f" || fail "$f differs after kill -9 and resume"
done
# Every frame has its contact network (frame_contacts = true), and the last one is the same.
[ "$(ls "$work/killed/frames" | grep -c '^contacts_')" -eq "$(ls "$work/killed/frames" | grep -c '^frame_')" ] ||
  fail "not every frame has a contacts file"
last=$(ls "$work/straight/frames" | grep '^contacts_' | tail -n 1)
cmp -s "$work/straight/frames/$last" "$work/killed/frames/$last" || fail "$last differs after kill -9 and resume"
[ "$(wc -l < "$work/straight/breaks.csv")" -gt 1 ] || fail "no bond broke: the test must crush"

# SIGTERM: exit 130, a checkpoint is written, and the run resumes to the same end.
"$crumble" run "$scene" --out "$work/term" > "$work/term.log" 2>&1 &
pid=$!
sleep 4
kill -TERM $pid; wait $pid; code=$?
[ $code -eq 130 ] || fail "SIGTERM gave exit $code"
[ -f "$work/term/checkpoint.bin" ] || fail "SIGTERM left no checkpoint"
"$crumble" run "$scene" --resume "$work/term" > "$work/term2.log" 2>&1 || fail "resume after SIGTERM failed"
[ "$(state_hash "$work/term")" = "$want" ] || fail "state after SIGTERM and resume differs"
cmp -s "$work/straight/history.csv" "$work/term/history.csv" || fail "history differs after SIGTERM and resume"

# Refused: another scene (a different --set), a folder without a checkpoint, a damaged file.
"$crumble" run "$scene" --resume "$work/term" --set stage.shear.friction=0.2 > "$work/out" 2>&1; code=$?
[ $code -eq 2 ] && grep -q "another scene" "$work/out" || fail "resume with another --set not refused ($code)"
mkdir -p "$work/empty"
"$crumble" run "$scene" --resume "$work/empty" > "$work/out" 2>&1; code=$?
[ $code -eq 2 ] && grep -q "checkpoint.bin" "$work/out" || fail "resume without a checkpoint not refused ($code)"
printf 'X' | dd of="$work/term/checkpoint.bin" bs=1 seek=1000 conv=notrunc 2>/dev/null
"$crumble" run "$scene" --resume "$work/term" > "$work/out" 2>&1; code=$?
[ $code -eq 2 ] && grep -q "checksum mismatch" "$work/out" || fail "corrupted checkpoint not refused ($code)"
echo "resume: all checks passed"
