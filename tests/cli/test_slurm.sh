#!/usr/bin/env bash
# validation/run_matrix.sh --slurm against a real Slurm (tools/local-slurm.sh start): the
# matrix survives a requeue, a SIGKILL, a full disk, a corrupted checkpoint and a second copy,
# and ends bit for bit as the same jobs run without Slurm (--one).
#   1. scenes/small_triaxial.toml, frictions 0.2 and 0.4 at 400 kPa, sheared to 1%: submitted
#      with --wait; a second submission and a local run of the same folder are refused while
#      its jobs are queued; part-way, one case gets SIGUSR1 as before its time limit (it
#      checkpoints and requeues itself), the other is requeued (scontrol requeue). Every case
#      completes, the gather job writes the report, and the state hash, history, breaks, PSD
#      and final state of each case equal those of the case run with --one from the same
#      prepared state.
#   2. tests/cli/scenes/resume_triaxial.toml, two frictions: its preparation is killed with
#      SIGKILL part-way, so the job fails; the arrays of its cases never start and the gather
#      job names the preparation, its exit and the cases not run (--wait exits 1). The
#      preparation then meets a full disk (exit 4, the checkpoint kept), a corrupted checkpoint
#      (refused naming the file), a second --one on the same job (refused) and SIGTERM (exit
#      130 through the script); resubmitted, the matrix completes without rerunning what was
#      done, every file equal to a matrix run without interruption.
#   test_slurm.sh SOURCE_DIR CRUMBLE_BINARY WORK_DIR
# Needs a running Slurm: SLURM_CONF, or SOURCE_DIR/build/local-slurm/slurm.conf.
set -u
src=$1; crumble=$(realpath "$2"); work=$(realpath -m "$3")
export SLURM_CONF=${SLURM_CONF:-$src/build/local-slurm/slurm.conf}
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
rm_sh=$src/validation/run_matrix.sh
sinfo -h > /dev/null 2>&1 || fail "no Slurm answers at $SLURM_CONF: start one with tools/local-slurm.sh start"
[[ $(sinfo -h -o %c) == "$(nproc)" ]] || fail "the Slurm node offers $(sinfo -h -o %c) CPUs, this machine has $(nproc)"
field() { sed -n "s/.*\"$2\": \"\([0-9a-f]*\)\".*/\1/p" "$1/summary.json" | head -n1; }
# until_true SECONDS WHAT COMMAND...: polls COMMAND every 0.2 s.
until_true() {
  local limit=$(($1 * 5)) what=$2 n=0
  shift 2
  until "$@"; do
    n=$((n + 1)); ((n < limit)) || fail "timed out waiting for $what"
    sleep 0.2
  done
}
# same_case A B: the two case folders end bit for bit the same.
same_case() {
  local f
  [[ -n $(field "$1" state_hash) && $(field "$1" state_hash) == "$(field "$2" state_hash)" ]] ||
    fail "state hash of $1 ($(field "$1" state_hash)) differs from $2 ($(field "$2" state_hash))"
  for f in history.csv breaks.csv psd.csv final.csv; do
    cmp -s "$1/$f" "$2/$f" || fail "$f of $1 differs from $2"
  done
}
# Jobs left queued by a failing check are cancelled.
cancel_jobs() {
  local f
  for f in "$work"/*/slurm/jobs.txt; do [[ ! -f $f ]] || scancel $(awk '{print $1}' "$f") 2>/dev/null; done
  return 0
}
trap cancel_jobs EXIT
start=$SECONDS

# ---- 1. the CI matrix, one case requeued part-way -------------------------------------------
m1=(--scene scenes/small_triaxial.toml --frictions "0.2 0.4" --stresses 400e3 --uncrushable-stress none
    --set stage.shear.axial_strain=0.01 --crumble "$crumble")
out=$work/matrix
timeout 3600 "$rm_sh" "${m1[@]}" --out "$out" --slurm --wait --time 30:00 > "$work/matrix.out" 2>&1 &
waiter=$!
until_true 60 "the submission" grep -qs ' gather$' "$out/slurm/jobs.txt"
"$rm_sh" "${m1[@]}" --out "$out" --slurm > "$work/again.out" 2>&1; code=$?
[[ $code == 2 ]] && grep -q "already submitted" "$work/again.out" || fail "a second submission was not refused ($code): $(cat "$work/again.out")"
"$rm_sh" "${m1[@]}" --out "$out" > "$work/local.out" 2>&1; code=$?
[[ $code == 2 ]] && grep -q "submitted to Slurm" "$work/local.out" || fail "a local run beside the Slurm jobs was not refused ($code)"

# Task 0 (mu 0.2) gets what Slurm sends before the time limit, SIGUSR1 to the batch shell: it
# checkpoints and requeues itself. Task 1 (mu 0.4) is requeued by scontrol (SIGTERM to all).
array=$(awk '$2 == "cases_s400e3" {print $1}' "$out/slurm/jobs.txt")
pending() { [[ $(squeue -h -j "$1" -o %T 2>/dev/null) == PENDING ]]; }
interrupt() {  # interrupt TASK CASE HOW...: when CASE shears, HOW; then let the requeued job start
  local task=${array}_$1 dir=$out/$2
  shift 2
  until_true 1800 "shearing rows of $dir" grep -qs ',shear,' "$dir/history.csv"
  [[ $(squeue -h -j "$task" -o %C) == 1 ]] || fail "$task holds $(squeue -h -j "$task" -o %C) CPUs, not one"
  "$@" "$task" || fail "$* $task failed"
  until_true 120 "$task to be requeued" pending "$task"
  # Slurm holds a requeued job back for two minutes; the test lets it start in 5 s (at once, it
  # can reach the node within the second its last run ended there and be refused, "Job
  # credential revoked").
  scontrol update jobid="$task" StartTime=now+5 || fail "could not release the requeued job $task"
}
interrupt 0 s400e3_mu0.2 scancel --batch --signal=USR1
interrupt 1 s400e3_mu0.4 scontrol requeue
wait "$waiter"; code=$?
[[ $code == 0 ]] || fail "the matrix run through Slurm failed ($code): $(tail -20 "$work/matrix.out")"
grep -q 'gather: all 3 jobs finished' "$work/matrix.out" || fail "--wait did not show the gather job's result"
[[ -s $out/REPORT.md ]] || fail "the gather job wrote no report"
for c in s400e3_mu0.2 s400e3_mu0.4; do
  grep -q '"resumed_from_step": [0-9]' "$out/$c/summary.json" || fail "$c did not resume from its checkpoint"
done
grep -q "time limit near, checkpoint written, Slurm job .* requeued" "$out/s400e3_mu0.2.log" ||
  fail "SIGUSR1 did not make the job requeue itself: $(tail -3 "$out/s400e3_mu0.2.log")"
# The same cases run here with --one, from the same prepared state (copied), never interrupted.
ref=$work/matrix-local
mkdir -p "$ref" && cp -r "$out/prep_s400e3" "$ref/"
for c in s400e3_mu0.2 s400e3_mu0.4; do
  "$rm_sh" "${m1[@]}" --out "$ref" --one "$c" > "$work/local-$c.out" 2>&1 || fail "--one $c failed: $(tail -3 "$ref/$c.log")"
  same_case "$out/$c" "$ref/$c"
done
echo "slurm: matrix with a requeued case matches --one ($((SECONDS - start)) s)"

# ---- 2. a preparation killed, then a full disk, a corrupted checkpoint, a second copy -----------
m2=(--scene tests/cli/scenes/resume_triaxial.toml --frictions "0.3 0.5" --stresses 1e6 --uncrushable-stress none
    --crumble "$crumble")
out=$work/faults
prep=$out/prep_s1e6
timeout 1800 "$rm_sh" "${m2[@]}" --out "$out" --slurm --wait > "$work/faults.out" 2>&1 &
waiter=$!
until_true 600 "a checkpoint of the preparation" test -f "$prep/checkpoint.bin"
pid=$(pgrep -f -- "--out $prep --prepare") || fail "no crumble process of the preparation found"
kill -KILL "$pid"
wait "$waiter"; code=$?
[[ $code == 1 ]] || fail "--wait gave $code after the preparation was killed (want 1): $(tail -20 "$work/faults.out")"
grep -q "NOT FINISHED prep_s1e6: stopped" "$work/faults.out" && grep -q "crumble exited with 137" "$work/faults.out" ||
  fail "the gather job does not say that the preparation was killed: $(cat "$work/faults.out")"
for c in s1e6_mu0.3 s1e6_mu0.5; do
  grep -q "NOT FINISHED $c: not run: its preparation prep_s1e6 did not finish" "$work/faults.out" ||
    fail "the gather job does not list $c as not run"
  [[ ! -e $out/$c.log ]] || fail "case $c started although its preparation failed"
done
! compgen -G "$out/slurm/crumble-cases_s1e6-*.out" > /dev/null || fail "the array of a failed preparation ran"
[[ ! -f $out/REPORT.md ]] || fail "a report was written for an unfinished matrix"
[[ -z $(squeue -h -n crumble-cases_s1e6 -o %i) ]] || fail "the arrays of a failed preparation are still queued"

cp "$prep/checkpoint.bin" "$work/saved.bin"
ln -sfn /dev/full "$prep/checkpoint.bin.tmp"  # over a temporary file the SIGKILL may have left
"$rm_sh" "${m2[@]}" --out "$out" --one prep_s1e6 > "$work/full.out" 2>&1; code=$?
[[ $code == 4 ]] || fail "a full disk gave exit $code (want 4)"
grep -q "checkpoint.bin.tmp.*No space left" "$out/prep_s1e6.log" || fail "the disk-full message does not name the file"
cmp -s "$prep/checkpoint.bin" "$work/saved.bin" || fail "a full disk changed the last good checkpoint"
rm -f "$prep/checkpoint.bin.tmp"  # crumble removes its temporary file (here the link) when the write fails

printf 'X' | dd of="$prep/checkpoint.bin" bs=1 seek=1000 conv=notrunc 2>/dev/null
"$rm_sh" "${m2[@]}" --out "$out" --one prep_s1e6 > "$work/corrupt.out" 2>&1; code=$?
[[ $code == 2 ]] || fail "a corrupted checkpoint gave exit $code (want 2)"
grep -q "$prep/checkpoint.bin: checksum mismatch" "$out/prep_s1e6.log" || fail "the corrupted checkpoint is not named: $(tail -3 "$out/prep_s1e6.log")"
grep -q "remove $prep" "$work/corrupt.out" || fail "no advice for a checkpoint that cannot be used: $(cat "$work/corrupt.out")"
cp "$work/saved.bin" "$prep/checkpoint.bin"

"$rm_sh" "${m2[@]}" --out "$out" --one prep_s1e6 > "$work/first.out" 2>&1 &
first=$!
running() { pgrep -f -- "$1" > /dev/null; }
until_true 60 "the resumed preparation" running "--resume $prep"
"$rm_sh" "${m2[@]}" --out "$out" --one prep_s1e6 > "$work/second.out" 2>&1; code=$?
[[ $code == 75 ]] && grep -q "running elsewhere" "$work/second.out" || fail "a second copy of a running job was not refused ($code)"
kill -TERM "$first"; wait "$first"; code=$?
[[ $code == 130 ]] || fail "SIGTERM to --one gave exit $code (want 130: crumble checkpoints and stops)"
cmp -s "$prep/checkpoint.bin" "$work/saved.bin" && fail "SIGTERM through --one wrote no new checkpoint"

timeout 1800 "$rm_sh" "${m2[@]}" --out "$out" --slurm --wait > "$work/faults2.out" 2>&1 || fail "the resubmitted matrix failed: $(tail -20 "$work/faults2.out")"
grep -q 'gather: all 3 jobs finished' "$work/faults2.out" || fail "the resubmitted matrix did not gather"
grep -q '"resumed_from_step": [0-9]' "$prep/summary.json" || fail "the preparation did not resume from its checkpoint"
# Run again, the finished matrix submits only the gather job.
timeout 600 "$rm_sh" "${m2[@]}" --out "$out" --slurm --wait > "$work/faults3.out" 2>&1 || fail "gathering a finished matrix failed"
grep -q 'prep_s1e6: prepared, not rerun' "$work/faults3.out" && [[ $(grep -c ' completed, not rerun' "$work/faults3.out") == 2 ]] ||
  fail "a finished matrix was submitted again: $(cat "$work/faults3.out")"
ref=$work/faults-local
for c in prep_s1e6 s1e6_mu0.3 s1e6_mu0.5; do
  "$rm_sh" "${m2[@]}" --out "$ref" --one "$c" > "$work/local-$c.out" 2>&1 || fail "--one $c failed"
done
# prepared.bin records wall-clock seconds, so the preparations compare by their rows; the cases
# sheared from them compare by everything.
for f in history.csv breaks.csv psd.csv; do
  cmp -s "$prep/$f" "$ref/prep_s1e6/$f" || fail "$f of the preparation differs after SIGKILL, full disk and resume"
done
for c in s1e6_mu0.3 s1e6_mu0.5; do same_case "$out/$c" "$ref/$c"; done
echo "slurm: all checks passed in $((SECONDS - start)) s"
