#!/usr/bin/env bash
# The paper's test matrix: 4 frictions x 4 confining stresses, plus the uncrushable specimens of
# Fig. 8b at one stress. Each confining stress is prepared once (`crumble run --prepare
# isotropic`: the specimen compressed at friction 0.01) and every case of that stress is sheared
# from the one prepared state (`crumble run --from`), the uncrushable ones with
# stage.shear.unbreakable_bonds = true.
#
#   validation/run_matrix.sh [--scene SCENE] [--out DIR] [--jobs N] [--frictions "0.2 0.4 0.6 0.8"]
#       [--stresses "400e3 600e3 800e3 1000e3"] [--uncrushable-stress 400e3|none]
#       [--set KEY=VALUE ...] [--prep-set KEY=VALUE ...] [--preparations DIR]
#       [--crumble PATH] [--dry-run]
#   validation/run_matrix.sh [the same options] --one CASE     # run (or continue) one case
#   validation/run_matrix.sh [the same options] --slurm [--wait] [--partition P] [--account A]
#       [--time LIMIT] [--mem SIZE] [--sbatch-arg ARG ...] [--dry-run]
#   validation/run_matrix.sh [the same options] --gather       # the report, once all finished
#
# Folders: DIR/prep_s<stress> (the prepared state, DIR/prep_s<stress>/prepared.bin), then
# DIR/s<stress>_mu<mu> and DIR/s<stress>_mu<mu>_uncrushable; the log of each is DIR/<name>.log.
# `--set` options go to every shearing case (not to the preparations), e.g. a shorter
# stage.shear.axial_strain; `--prep-set` options to the preparations and so to every case (a
# case repeats every key that acted before its prepared state). `--preparations DIR` shears
# from another matrix folder's finished preparations (linked in) instead of preparing anew. Order: the uncrushable stress first, its preparation, then its
# cases, while the other stresses are prepared on the free cores.
# Every run writes a checkpoint every 10 minutes of wall time; a stopped case (Ctrl-C, SIGTERM,
# a kill, a reboot) continues from its checkpoint next time (--resume), a completed one is never
# rerun. A case whose inputs changed (another scene file or options, or a preparation redone
# since it started) is refused with a message: remove its folder to rerun it. A case holds DIR/<name>.lock while it runs, so a second copy of this
# script on the same folder skips it instead of mixing two runs in one folder.
#
# --slurm submits the unfinished jobs with sbatch and returns: one job per preparation, then per
# stress one job array of its cases (afterok on the preparation; cancelled if it fails), then a
# gather job (afterany on all of them) that runs --gather. Every job is `--one NAME` of this
# script with one CPU, --requeue and SIGUSR1 120 s before its time limit: crumble then gets
# SIGTERM, writes its checkpoint, and the job requeues itself to continue from it; a job
# requeued or preempted by Slurm (SIGTERM) continues from its checkpoint likewise. The scripts
# and the job ids are kept in DIR/slurm/ with the jobs' output (DIR/slurm/<job name>-<id>.out).
# The sbatch options (--partition, --account, --time, --mem, --sbatch-arg) go to every job.
# --wait waits for the gather job and exits non-zero unless every case completed. A matrix whose
# jobs are still queued or running is not submitted again, and not run locally meanwhile.
# --gather: when every job has finished, DIR/REPORT.md and DIR/figures/ (validation/report.py);
# otherwise it names each job that did not finish and why, and exits 1. It runs the report with
# $PYTHON (default /usr/bin/python3, which needs Debian's python3-numpy and python3-matplotlib).
set -euo pipefail

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
SCENE=scenes/paper_triaxial.toml
OUT=""
JOBS=$(nproc)
FRICTIONS="0.2 0.4 0.6 0.8"
STRESSES="400e3 600e3 800e3 1000e3"
UNC_STRESS=400e3
CRUMBLE=${CRUMBLE:-$REPO/build/bin/crumble}
DRY=0
ONE=""
EXTRA=()
PREP_EXTRA=()    # --prep-set: for the preparations, and so for every case sheared from them
PREPS=""         # --preparations DIR: another matrix folder whose preparations are used
SLURM=0
WAIT=0
GATHER=0
SBATCH=()        # options for every sbatch
SIGNAL_BEFORE=120  # seconds before the time limit at which a job is told to checkpoint and requeue

usage() { sed -n '2,47p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit "${1:-0}"; }
die() { echo "run_matrix.sh: $*" >&2; exit 2; }

while (($#)); do
  case $1 in
    --scene) SCENE=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --jobs) JOBS=$2; shift 2 ;;
    --frictions) FRICTIONS=$2; shift 2 ;;
    --stresses) STRESSES=$2; shift 2 ;;
    --uncrushable-stress) UNC_STRESS=$2; shift 2 ;;
    --set) EXTRA+=(--set "$2"); shift 2 ;;
    --prep-set) PREP_EXTRA+=(--set "$2"); shift 2 ;;
    --preparations) PREPS=$2; shift 2 ;;
    --crumble) CRUMBLE=$2; shift 2 ;;
    --one) ONE=$2; shift 2 ;;
    --dry-run) DRY=1; shift ;;
    --slurm) SLURM=1; shift ;;
    --wait) WAIT=1; shift ;;
    --gather) GATHER=1; shift ;;
    --partition|--account|--time|--mem) SBATCH+=("$1=$2"); shift 2 ;;
    --sbatch-arg) SBATCH+=("$2"); shift 2 ;;
    -h|--help) usage 0 ;;
    *) echo "run_matrix.sh: unknown argument '$1'" >&2; usage 2 ;;
  esac
done
[[ $JOBS =~ ^[1-9][0-9]*$ ]] || die "--jobs needs a positive integer, got '$JOBS'"
((SLURM || (!WAIT && ${#SBATCH[@]} == 0))) || die "--wait and the sbatch options (--partition, --account, --time, --mem, --sbatch-arg) go with --slurm"
(((SLURM + GATHER) + (${#ONE} > 0) <= 1)) || die "--slurm, --gather and --one exclude each other"
[[ -n $FRICTIONS ]] || die "--frictions is empty: give at least one friction"
[[ -e $CRUMBLE ]] && CRUMBLE=$(realpath "$CRUMBLE")  # the cases run from the repository

# The scene as crumble will see it: crumble runs from the repository, so a scene inside it is
# passed by its repository-relative path (that is what summary.json records).
if [[ -f $SCENE ]]; then SCENE_ABS=$(realpath "$SCENE")
elif [[ -f $REPO/$SCENE ]]; then SCENE_ABS=$(realpath "$REPO/$SCENE")
else die "scene '$SCENE' not found (relative to $PWD or $REPO)"; fi
SCENE_ARG=${SCENE_ABS#"$REPO"/}
STEM=$(basename "$SCENE_ABS" .toml)
[[ -n $OUT ]] || OUT=$REPO/out/matrix-$STEM
OUT=$(realpath -m "$OUT")
if ((!DRY)); then
  [[ -x $CRUMBLE ]] || die "no crumble binary at '$CRUMBLE' (build it, or pass --crumble PATH)"
  mkdir -p "$OUT"
  # --preparations DIR: each stress's preparation is DIR's, linked in as OUT/prep_s<stress>; it
  # must have finished there (it is never run through the link).
  if [[ -n $PREPS ]]; then
    [[ ${#PREP_EXTRA[@]} == 0 ]] || die "--preparations and --prep-set exclude each other: the preparations are those of $PREPS"
    PREPS=$(realpath -m "$PREPS")
    for s in $STRESSES $([[ $UNC_STRESS == none ]] || echo "$UNC_STRESS"); do
      grep -qs '"status": "prepared"' "$PREPS/prep_s$s/summary.json" && [[ -f $PREPS/prep_s$s/prepared.bin ]] ||
        die "--preparations $PREPS: prep_s$s has not finished there (no prepared.bin); finish that matrix's preparation first"
      [[ -e $OUT/prep_s$s ]] || ln -s "$PREPS/prep_s$s" "$OUT/prep_s$s"
      [[ $(realpath "$OUT/prep_s$s") == "$(realpath "$PREPS/prep_s$s")" ]] ||
        die "$OUT/prep_s$s is another preparation than $PREPS/prep_s$s; remove it or use another --out"
    done
  fi
fi

# The job list, "name stress mu breakable" (mu and breakable "-" for a preparation), in order.
JOBS_LIST=()
ordered=()
for s in $STRESSES; do [[ $s == "$UNC_STRESS" ]] && ordered+=("$s"); done
for s in $STRESSES; do [[ $s == "$UNC_STRESS" ]] || ordered+=("$s"); done
[[ $UNC_STRESS != none && " $STRESSES " != *" $UNC_STRESS "* ]] && ordered+=("$UNC_STRESS")
for s in "${ordered[@]}"; do
  JOBS_LIST+=("prep_s$s $s - -")
  if [[ " $STRESSES " == *" $s "* ]]; then
    for mu in $FRICTIONS; do JOBS_LIST+=("s${s}_mu${mu} $s $mu true"); done
  fi
  if [[ $s == "$UNC_STRESS" ]]; then
    for mu in $FRICTIONS; do JOBS_LIST+=("s${s}_mu${mu}_uncrushable $s $mu false"); done
  fi
done

job_of() {  # the job list entry of a name, in JOB
  local j
  for j in "${JOBS_LIST[@]}"; do [[ ${j%% *} == "$1" ]] && { JOB=$j; return 0; }; done
  return 1
}
status_of() { sed -n 's/.*"status": "\([^"]*\)".*/\1/p' "$OUT/$1/summary.json" 2>/dev/null | head -n1; }
finished() {  # a preparation that saved its state, or a case that completed
  local st; st=$(status_of "$1")
  if [[ $1 == prep_* ]]; then [[ $st == prepared && -f $OUT/$1/prepared.bin ]]; else [[ $st == completed ]]; fi
}
# Held by a running job (this script's or another's): flock -n fails while the lock is taken.
busy() { [[ -e $OUT/$1.lock ]] && ! flock -n "$OUT/$1.lock" true; }
json_number() { grep -o "\"$2\": [-0-9.eE+]*" "$1" | head -n1 | awk '{print $2}'; }
# Wall time of a job's stages, earlier processes and (for a case) its preparation included.
stage_seconds() { grep -o '"seconds": [-0-9.eE+]*' "$OUT/$1/summary.json" | awk '{s += $2} END {print s + 0}'; }
prepared_hash() {  # the hash of the prepared state a preparation saved (its summary.json)
  sed -n 's/.*"prepared": {"file": "[^"]*", "hash": "\([0-9a-f]*\)".*/\1/p' "$OUT/$1/summary.json" 2>/dev/null
}

# The crumble options of one job, without --out/--resume/--from, in ARGS.
args_of() {
  local name stress mu breakable
  read -r name stress mu breakable <<< "$1"
  if [[ $mu == - ]]; then
    ARGS=(--prepare isotropic --set "stage.isotropic.confining_stress=$stress" "${PREP_EXTRA[@]}"
          --set output.checkpoint_minutes=10)
  else
    ARGS=(--set "stage.isotropic.confining_stress=$stress" "${PREP_EXTRA[@]}"
          --set "stage.shear.confining_stress=$stress" --set "stage.shear.friction=$mu")
    [[ $breakable == true ]] || ARGS+=(--set stage.shear.unbreakable_bonds=true)
    ARGS+=("${EXTRA[@]}" --set output.checkpoint_minutes=10)
  fi
}

state() {  # completed | prepared | running | stopped (<why>) | waiting | missing
  local name=$1
  if finished "$name"; then [[ $name == prep_* ]] && echo prepared || echo completed
  elif busy "$name"; then echo running
  elif [[ -f $OUT/$name/checkpoint.bin ]]; then
    local why; why=$(status_of "$name" || true)
    echo "stopped (${why:-killed before its summary was written}; continues from its checkpoint)"
  elif [[ -d $OUT/$name ]]; then echo "stopped before its first checkpoint (rerun from the start)"
  elif [[ $name != prep_* ]] && ! finished "prep_s$(awk '{print $2}' <<< "$JOB")"; then echo "waiting for its preparation"
  else echo missing; fi
}

# Runs crumble (the arguments) in the background and waits for it, passing SIGTERM and SIGINT
# on to it; SIGUSR1 (Slurm's warning before the time limit) also sets TIME_UP. crumble then
# writes its checkpoint and exits with 130. Returns crumble's exit code.
CHILD=""
TIME_UP=0
SIGNALLED=0
STOPPING=0
run_forwarding() {
  "$@" &
  CHILD=$!
  local rc
  while :; do
    SIGNALLED=0
    wait "$CHILD" && rc=0 || rc=$?
    ((SIGNALLED)) || break
    # A trap cut the wait short: wait again, unless that wait already returned crumble's status.
    kill -0 "$CHILD" 2>/dev/null && continue
    local again=0
    wait "$CHILD" && again=0 || again=$?
    ((again == 127)) || rc=$again
    break
  done
  CHILD=""
  return "$rc"
}
forward() { SIGNALLED=1; STOPPING=1; [[ -z $CHILD ]] || kill -TERM "$CHILD" 2>/dev/null || true; }

# Runs (or continues) one job in the foreground; exit 0 when it is finished. Under Slurm a job
# told that its time is up (SIGUSR1) checkpoints and requeues itself (exit 0 once requeued).
run_one() {
  job_of "$1" || die "no case '$1' in this matrix (cases: $(printf '%s ' "${JOBS_LIST[@]%% *}"))"
  trap forward TERM INT
  trap 'TIME_UP=1; forward' USR1
  local name stress mu breakable
  read -r name stress mu breakable <<< "$JOB"
  args_of "$JOB"
  local dir=$OUT/$name prep=$OUT/prep_s$stress
  local inputs
  inputs=$(printf '%s\n' "scene $SCENE_ARG $(sha256sum < "$SCENE_ABS" | cut -c1-16)" "${ARGS[@]}")
  [[ $mu == - ]] || inputs+=$'\n'"from $(prepared_hash "prep_s$stress")"
  exec 9> "$OUT/$name.lock"
  flock -n 9 || { echo "run_matrix.sh: $name is running elsewhere (lock $OUT/$name.lock)" >&2; return 75; }
  if [[ -f $dir/inputs.txt ]] && [[ $(cat "$dir/inputs.txt") != "$inputs" ]]; then
    echo "run_matrix.sh: $name was started with other inputs (compare $dir/inputs.txt with:" >&2
    printf '%s\n' "$inputs" | sed 's/^/    /' >&2
    echo "); remove $dir to rerun it with these" >&2
    return 3
  fi
  finished "$name" && return 0
  if [[ $mu != - ]] && ! finished "prep_s$stress"; then
    echo "run_matrix.sh: $name needs its preparation prep_s$stress, which has not finished" >&2; return 3
  fi
  cd "$REPO"
  ((!STOPPING)) || return 130  # told to stop before crumble started
  local rc=0
  if [[ -f $dir/checkpoint.bin ]]; then
    [[ -f $dir/inputs.txt ]] || printf '%s\n' "$inputs" > "$dir/inputs.txt"
    run_forwarding stdbuf -oL "$CRUMBLE" run "$SCENE_ARG" --resume "$dir" "${ARGS[@]}" >> "$OUT/$name.log" 2>&1 || rc=$?
  else
    rm -rf "${dir:?}"
    mkdir -p "$dir"
    printf '%s\n' "$inputs" > "$dir/inputs.txt"
    local from=()
    [[ $mu == - ]] || from=(--from "$prep/prepared.bin")
    run_forwarding stdbuf -oL "$CRUMBLE" run "$SCENE_ARG" --out "$dir" "${from[@]}" "${ARGS[@]}" > "$OUT/$name.log" 2>&1 || rc=$?
    [[ ! -d $dir ]] || printf '%s\n' "$inputs" > "$dir/inputs.txt"  # crumble created the folder anew
  fi
  if ((rc)); then
    echo "run_matrix.sh: $name: crumble exited with $rc on $(hostname -s) at $(date -u '+%F %T') UTC" >> "$OUT/$name.log"
    if ((rc == 2)) && [[ -f $dir/checkpoint.bin ]]; then
      echo "run_matrix.sh: $name could not continue from $dir/checkpoint.bin ($(grep -v '^run_matrix.sh' "$OUT/$name.log" | tail -n 1)); remove $dir to rerun it from the start" | tee -a "$OUT/$name.log" >&2
    fi
    if ((TIME_UP && rc == 130)) && [[ -n ${SLURM_JOB_ID:-} ]]; then
      if scontrol requeue "$SLURM_JOB_ID"; then
        echo "run_matrix.sh: $name: time limit near, checkpoint written, Slurm job $SLURM_JOB_ID requeued" >> "$OUT/$name.log"
        return 0
      fi
      echo "run_matrix.sh: $name: could not requeue Slurm job $SLURM_JOB_ID; resubmit the matrix to continue" >&2
    fi
    return "$rc"
  fi
  finished "$name"
}

if [[ -n $ONE ]]; then run_one "$ONE"; exit $?; fi

hms() { awk -v s="$1" 'BEGIN {printf "%dh%02dm", s / 3600, (s % 3600) / 60}'; }

report() {  # the state of every job and what remains
  local j name todo=0 running=0
  local how="$JOBS at a time"
  ((!SLURM)) || how="as Slurm jobs"
  echo "matrix: $SCENE_ARG -> $OUT (${#JOBS_LIST[@]} jobs: $(grep -c . <<< "$(printf '%s\n' "${JOBS_LIST[@]}" | grep '^prep_')") preparations and the cases sheared from them; $how)"
  for j in "${JOBS_LIST[@]}"; do
    JOB=$j; name=${j%% *}
    local st; st=$(state "$name")
    local took=""
    if [[ $st == completed || $st == prepared ]]; then took=" in $(hms "$(stage_seconds "$name")")"; fi
    printf '  %-28s %s%s\n' "$name" "$st" "$took"
    [[ $st == running ]] && running=$((running + 1))
    [[ $st == completed || $st == prepared || $st == running ]] || todo=$((todo + 1))
  done
  echo "remaining: $todo job(s) to run, $running running"
}

# The options that name this matrix, for the --one and --gather calls of the driver and the jobs.
MATRIX_ARGS=(--scene "$SCENE_ARG" --out "$OUT" --frictions "$FRICTIONS" --stresses "$STRESSES"
             --uncrushable-stress "$UNC_STRESS" "${EXTRA[@]}" "${PREP_EXTRA[@]/--set/--prep-set}" --crumble "$CRUMBLE")
SLURM_DIR=$OUT/slurm

# The Slurm jobs recorded in DIR/slurm/jobs.txt ("id name" lines) that are still queued or running.
live_slurm_jobs() {
  [[ -f $SLURM_DIR/jobs.txt ]] || return 0
  command -v squeue > /dev/null ||
    die "$SLURM_DIR/jobs.txt lists Slurm jobs of this matrix, but there is no squeue here to see whether they still run; run where Slurm is, or remove the file if they are over"
  local id name
  while read -r id name; do
    [[ -n $(squeue -h -j "$id" -o %i 2>/dev/null) ]] && echo "$id ($name)"
  done < "$SLURM_DIR/jobs.txt"
  return 0
}

if ((GATHER)); then
  # Every job finished: the report. Otherwise each job that did not, with the end of its log.
  mkdir -p "$SLURM_DIR"
  missing=0
  for j in "${JOBS_LIST[@]}"; do
    JOB=$j; name=${j%% *}
    finished "$name" && continue
    missing=$((missing + 1))
    st=$(state "$name")
    if [[ $st == "waiting for its preparation" ]]; then
      st="not run: its preparation prep_s$(awk '{print $2}' <<< "$j") did not finish"
    fi
    echo "NOT FINISHED $name: $st"
    [[ ! -s $OUT/$name.log ]] || grep -v '^[[:space:]]*$' "$OUT/$name.log" | tail -n 3 | sed 's/^/    /'
  done
  if ((missing)); then
    echo "gather: $missing of ${#JOBS_LIST[@]} jobs did not finish (above, each with the end of its log $OUT/<name>.log); no report written. Resubmit the matrix to continue them from their checkpoints."
    echo 1 > "$SLURM_DIR/gather.rc"
    exit 1
  fi
  rc=0
  "${PYTHON:-/usr/bin/python3}" "$REPO/validation/report.py" "$OUT" --out "$OUT/REPORT.md" --figures-dir "$OUT/figures" || rc=$?
  if ((rc)); then echo "gather: validation/report.py failed (exit $rc)"; else echo "gather: all ${#JOBS_LIST[@]} jobs finished; report $OUT/REPORT.md"; fi
  echo "$rc" > "$SLURM_DIR/gather.rc"
  exit "$rc"
fi

# The batch script of a job: job_script NAME KIND [CASE...], KIND one (a preparation), array
# (the cases, one per task) or gather.
job_script() {
  local name=$1 kind=$2 output="$SLURM_DIR/%x-%j.out"
  shift 2
  [[ $kind == array ]] && output="$SLURM_DIR/%x-%A_%a.out"
  echo "#!/bin/bash"
  echo "#SBATCH --job-name=crumble-$name"
  echo "#SBATCH --output=$output"
  echo "#SBATCH --open-mode=append"
  echo "#SBATCH --ntasks=1"
  echo "#SBATCH --cpus-per-task=1"
  if [[ $kind != gather ]]; then
    echo "#SBATCH --requeue"
    echo "#SBATCH --signal=B:USR1@$SIGNAL_BEFORE"
    echo "# Runs or continues (from its checkpoint) one job of the matrix; SIGUSR1 before the time"
    echo "# limit makes it checkpoint and requeue itself. Progress: $OUT/<name>.log"
  fi
  local cmd
  cmd=$(printf '%q ' "$REPO/validation/run_matrix.sh" "${MATRIX_ARGS[@]}")
  case $kind in
    one) echo "exec $cmd--one $name" ;;
    array) echo "cases=($(printf '%q ' "$@"))"
           echo "exec $cmd--one \"\${cases[\$SLURM_ARRAY_TASK_ID]}\"" ;;
    gather) echo "exec $cmd--gather" ;;
  esac
}

# sbatch SBATCH-OPTIONS... SCRIPT: the job id (or, in a dry run, a placeholder name).
submit() {
  local label=$1; shift
  if ((DRY)); then
    echo "sbatch $(printf '%q ' "${SBATCH[@]}" "$@")" >&2  # stderr: stdout is the id
    echo "<$label>"
    return 0
  fi
  local out
  out=$(sbatch --parsable "${SBATCH[@]}" "$@") || die "sbatch refused $label (sbatch ${SBATCH[*]} $*): fix the options above and submit again"
  out=${out%%;*}
  echo "$out $label" >> "$SLURM_DIR/jobs.txt"
  echo "$out"
}

slurm_matrix() {
  if ((!DRY)); then
    command -v sbatch > /dev/null || die "--slurm needs the Slurm commands (sbatch, squeue, scontrol) on PATH; without Slurm run the same command without --slurm"
    mkdir -p "$SLURM_DIR"
    exec 8> "$SLURM_DIR/submit.lock"
    flock -n 8 || die "another run_matrix.sh is submitting this matrix (lock $SLURM_DIR/submit.lock)"
    local live
    live=$(live_slurm_jobs)
    [[ -z $live ]] || die "this matrix ($OUT) is already submitted and its jobs are queued or running: $(echo $live); wait for them (squeue) or cancel them (scancel) before submitting it again"
    local j busy_names=()
    for j in "${JOBS_LIST[@]}"; do busy "${j%% *}" && busy_names+=("${j%% *}"); done
    ((${#busy_names[@]} == 0)) || die "jobs ${busy_names[*]} of this matrix are running here (locks in $OUT): another run_matrix.sh works on this folder; let it finish or stop it, then submit"
    rm -f "$SLURM_DIR/jobs.txt" "$SLURM_DIR/gather.rc"
  fi
  local s j name stress mu deps=() graph=() prep_id cases
  for s in "${ordered[@]}"; do
    prep_id=""
    if ! finished "prep_s$s"; then
      if ((DRY)); then echo "--- job script prep_s$s.sbatch"; job_script "prep_s$s" one
      else job_script "prep_s$s" one > "$SLURM_DIR/prep_s$s.sbatch"; fi
      prep_id=$(submit "prep_s$s" "$SLURM_DIR/prep_s$s.sbatch")
      deps+=("$prep_id")
      graph+=("prep_s$s: job $prep_id")
    else
      graph+=("prep_s$s: prepared, not rerun")
    fi
    cases=()
    for j in "${JOBS_LIST[@]}"; do
      read -r name stress mu _ <<< "$j"
      [[ $stress == "$s" && $mu != - ]] || continue
      if finished "$name"; then graph+=("  $name: completed, not rerun"); else cases+=("$name"); fi
    done
    ((${#cases[@]})) || continue
    local file=$SLURM_DIR/cases_s$s.sbatch dep=()
    if ((DRY)); then echo "--- job script cases_s$s.sbatch"; job_script "cases_s$s" array "${cases[@]}"
    else job_script "cases_s$s" array "${cases[@]}" > "$file"; fi
    [[ -z $prep_id ]] || dep=(--dependency="afterok:$prep_id" --kill-on-invalid-dep=yes)
    local array_id
    array_id=$(submit "cases_s$s" "${dep[@]}" --array="0-$((${#cases[@]} - 1))" "$file")
    deps+=("$array_id")
    graph+=("  cases_s$s: array $array_id of ${#cases[@]} (${cases[*]})${prep_id:+, each after $prep_id succeeds}")
  done
  local gdep=()
  ((${#deps[@]} == 0)) || gdep=(--dependency="afterany:$(IFS=:; echo "${deps[*]}")")
  if ((DRY)); then echo "--- job script gather.sbatch"; job_script gather gather
  else job_script gather gather > "$SLURM_DIR/gather.sbatch"; fi
  local gather_id
  gather_id=$(submit gather "${gdep[@]}" "$SLURM_DIR/gather.sbatch")
  graph+=("gather: job $gather_id, after all of ${deps[*]:-nothing} end (afterany): $OUT/REPORT.md")
  echo "dependency graph:"
  printf '  %s\n' "${graph[@]}"
  ((!DRY)) || { echo "(dry run: nothing submitted)"; return 0; }
  exec 8>&-  # submitted: a second submission now meets the queued jobs, not this lock
  echo "submitted; follow with: squeue -j $(IFS=,; echo "${deps[*]:+${deps[*]},}$gather_id"); each job's progress in $OUT/<name>.log"
  ((WAIT)) || return 0
  while [[ -n $(squeue -h -j "$gather_id" -o %i 2>/dev/null) ]]; do sleep 10; done
  cat "$SLURM_DIR"/crumble-gather-"$gather_id".out 2>/dev/null || true
  [[ -f $SLURM_DIR/gather.rc ]] || die "the gather job $gather_id ended without a result (cancelled?): see $SLURM_DIR/crumble-gather-$gather_id.out"
  return "$(cat "$SLURM_DIR/gather.rc")"
}

if ((SLURM)); then
  report
  slurm_matrix
  exit $?
fi

if ((DRY)); then
  report
  echo "commands (run from $REPO, each with stdout and stderr to DIR/<name>.log):"
  for j in "${JOBS_LIST[@]}"; do
    JOB=$j
    read -r name stress mu breakable <<< "$j"
    st=$(state "$name")
    [[ $st == completed || $st == prepared ]] && { echo "  # $name: $st, not rerun"; continue; }
    [[ $st == running ]] && { echo "  # $name: running elsewhere, skipped"; continue; }
    args_of "$j"
    if [[ -f $OUT/$name/checkpoint.bin ]]; then echo "  $CRUMBLE run $SCENE_ARG --resume $OUT/$name ${ARGS[*]}"
    elif [[ $mu == - ]]; then echo "  $CRUMBLE run $SCENE_ARG --out $OUT/$name ${ARGS[*]}"
    else echo "  $CRUMBLE run $SCENE_ARG --out $OUT/$name --from $OUT/prep_s$stress/prepared.bin ${ARGS[*]}   # after prep_s$stress"; fi
  done
  exit 0
fi

live=$(live_slurm_jobs)
[[ -z $live ]] || die "this matrix ($OUT) is submitted to Slurm and its jobs are queued or running: $(echo $live); wait for them (squeue) or cancel them (scancel) before running it here"
report
declare -A PID_JOB=()
declare -A FAILED=()
stop() {
  echo "run_matrix.sh: stopping ${#PID_JOB[@]} running job(s)" >&2
  ((${#PID_JOB[@]})) && pkill -TERM -P "$(printf '%s,' "${!PID_JOB[@]}" | sed 's/,$//')" 2>/dev/null || true
  wait || true
  report
  exit 130
}
trap stop INT TERM

finish_one() {  # wait for any job to end and say how it ended
  local pid rc=0
  wait -n -p pid || rc=$?
  [[ -n ${pid:-} ]] || return 0
  local name=${PID_JOB[$pid]}
  unset "PID_JOB[$pid]"
  if finished "$name"; then echo "finished $name ($(hms "$(stage_seconds "$name")") of stages)"
  elif ((rc == 75)); then echo "skipped $name: running elsewhere"; FAILED[$name]=1
  else echo "FAILED $name (exit $rc): see $OUT/$name.log"; FAILED[$name]=1; fi
}

# A job is ready when it has not finished, is not running or failed here, and (a case) its
# preparation has finished; preparations that failed take their cases with them.
next_ready() {
  local j name stress mu
  for j in "${JOBS_LIST[@]}"; do
    read -r name stress mu _ <<< "$j"
    finished "$name" && continue
    [[ -n ${FAILED[$name]:-} ]] && continue
    [[ " ${PID_JOB[*]} " == *" $name "* ]] && continue
    if [[ $mu != - ]]; then
      [[ -n ${FAILED[prep_s$stress]:-} ]] && { FAILED[$name]=1; echo "not run $name: its preparation prep_s$stress failed"; continue; }
      finished "prep_s$stress" || continue
    fi
    READY=$name; return 0
  done
  return 1
}

while :; do
  while ((${#PID_JOB[@]} < JOBS)) && next_ready; do
    "${BASH_SOURCE[0]}" "${MATRIX_ARGS[@]}" --one "$READY" &
    PID_JOB[$!]=$READY
    echo "started $READY (pid $!)"
  done
  ((${#PID_JOB[@]})) || break
  finish_one
done
report
((${#FAILED[@]} == 0))
