#!/bin/sh
# Prepare once, shear many, through the command line: `--prepare isotropic` saves the state at
# the end of the isotropic stage and stops; `--from` shears from it with another friction, and
# its history, breaks, PSD and final state are byte for byte those of the run that went through
# the preparation itself with that friction, bonds breaking during shearing. A preparation
# stopped by SIGTERM and resumed still prepares; a run from a prepared state stopped and resumed
# ends the same; summary.json records the prepared state's hash; mismatches are refused (exit 2).
# With BENCH_ENGINE, its `state` mode on the prepared state runs the kernel set it is given
# (it names the set) and every set the CPU runs ends on the same state hash.
#   test_prepared.sh SOURCE_DIR CRUMBLE_BINARY WORK_DIR [BENCH_ENGINE]
set -u
src=$1; crumble=$2; work=$3; bench=${4:-}
scene="$src/tests/cli/scenes/resume_triaxial.toml"
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
field() { sed -n "s/.*\"$2\": \"\([0-9a-f]*\)\".*/\1/p" "$1/summary.json" | head -n1; }

"$crumble" run "$scene" --out "$work/straight" --set stage.shear.friction=0.3 > "$work/straight.log" 2>&1 || fail "straight run failed"
[ "$(wc -l < "$work/straight/breaks.csv")" -gt 1 ] || fail "no bond broke in shearing: the test must crush"

# The preparation, interrupted by SIGTERM part-way and resumed with the same options.
"$crumble" run "$scene" --out "$work/prep" --prepare isotropic > "$work/prep.log" 2>&1 &
pid=$!
sleep 2
kill -TERM $pid; wait $pid; code=$?
[ $code -eq 130 ] || fail "SIGTERM during the preparation gave exit $code"
[ ! -f "$work/prep/prepared.bin" ] || fail "an interrupted preparation left a prepared state"
"$crumble" run "$scene" --resume "$work/prep" >> "$work/prep.log" 2>&1 || fail "resumed preparation failed"
[ -f "$work/prep/prepared.bin" ] || fail "the resumed preparation saved no prepared state (the checkpoint forgot --prepare)"
grep -q '"status": "prepared"' "$work/prep/summary.json" || fail "the preparation's status is not 'prepared'"
grep -q '"name": "shear"' "$work/prep/summary.json" && fail "the preparation ran the shearing stage"
hash=$(sed -n 's/.*"prepared": {"file": "[^"]*", "hash": "\([0-9a-f]*\)".*/\1/p' "$work/prep/summary.json")
[ -n "$hash" ] || fail "the preparation's summary gives no hash of the prepared state"

# Shearing from it, with another friction, twice: once straight, once stopped and resumed.
"$crumble" run "$scene" --out "$work/from" --from "$work/prep/prepared.bin" --set stage.shear.friction=0.3 \
  > "$work/from.log" 2>&1 || fail "run from the prepared state failed: $(tail -2 "$work/from.log")"
for f in history.csv walls.csv breaks.csv psd.csv final.csv; do
  cmp -s "$work/straight/$f" "$work/from/$f" || fail "$f of the run from the prepared state differs from the straight run"
done
[ "$(field "$work/from" state_hash)" = "$(field "$work/straight" state_hash)" ] || fail "state hash differs"
grep -q "\"prepared_from\": {\"file\": \"$work/prep/prepared.bin\", \"hash\": \"$hash\"" "$work/from/summary.json" ||
  fail "summary.json does not record the prepared state it started from"

"$crumble" run "$scene" --out "$work/from2" --from "$work/prep/prepared.bin" --set stage.shear.friction=0.3 \
  --set output.checkpoint_every=2000 > "$work/from2.log" 2>&1 &
pid=$!
until [ -f "$work/from2/checkpoint.bin" ]; do sleep 0.1; kill -0 $pid 2>/dev/null || break; done
kill -KILL $pid 2>/dev/null; wait $pid 2>/dev/null
[ -f "$work/from2/checkpoint.bin" ] || fail "the run from the prepared state wrote no checkpoint"
[ ! -f "$work/from2/summary.json" ] || fail "the run from the prepared state ended before it could be killed"
"$crumble" run "$scene" --resume "$work/from2" --set stage.shear.friction=0.3 --set output.checkpoint_every=2000 \
  >> "$work/from2.log" 2>&1 || fail "resuming a run from a prepared state failed: $(tail -2 "$work/from2.log")"
cmp -s "$work/straight/history.csv" "$work/from2/history.csv" || fail "history differs after kill -9 and resume"
grep -q "\"hash\": \"$hash\"" "$work/from2/summary.json" || fail "the resumed run forgot the prepared state it started from"
# The prepared state's own state hash (the file's checksum also covers its wall times), kept
# through the resume too.
state=$(field "$work/prep" state_hash)
for run in from from2; do
  grep -q "\"prepared_state_hash\": \"$state\", \"after_stage\"" "$work/$run/summary.json" ||
    fail "$run/summary.json does not give the prepared state's state hash $state"
done

# Refused, naming what differs: an earlier key, a plain checkpoint, --from with --resume.
"$crumble" run "$scene" --out "$work/bad" --from "$work/prep/prepared.bin" --set stage.isotropic.confining_stress=2e6 > "$work/out" 2>&1; code=$?
[ $code -eq 2 ] && grep -q "stage.isotropic.confining_stress was 1000000 when it was prepared, this scene gives 2000000" "$work/out" ||
  fail "a prepared state of another confining stress was not refused by name ($code): $(cat "$work/out")"
"$crumble" run "$scene" --out "$work/bad" --from "$work/from2/checkpoint.bin" > "$work/out" 2>&1; code=$?
[ $code -eq 2 ] && grep -q "not a prepared specimen" "$work/out" || fail "a plain checkpoint was taken as a prepared state ($code)"
"$crumble" run "$scene" --resume "$work/from2" --from "$work/prep/prepared.bin" > "$work/out" 2>&1; code=$?
[ $code -eq 2 ] || fail "--from with --resume was not refused ($code)"

if [ -n "$bench" ]; then
  hashes=""
  for set in sse2 avx avx512; do
    "$bench" --instruction-set=$set state "$scene" "$work/prep/prepared.bin" 20 1 > "$work/bench_$set.log" 2>&1; code=$?
    if [ $code -ne 0 ]; then
      grep -q "this CPU does not report it" "$work/bench_$set.log" && continue
      fail "bench_engine state with $set failed ($code): $(tail -2 "$work/bench_$set.log")"
    fi
    line=$(grep '^median' "$work/bench_$set.log")
    echo "$line" | grep -q "kernels $set)" || fail "bench_engine state asked for $set ran: $line"
    hashes="$hashes $(echo "$line" | sed 's/.*state hash //')"
  done
  [ "$(echo $hashes | tr ' ' '\n' | sort -u | wc -l)" -eq 1 ] || fail "kernel sets end on different state hashes:$hashes"
fi
echo "prepared: all checks passed"
