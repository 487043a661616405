#!/usr/bin/env bash
# The paper's test matrix: 4 frictions x 4 confining stresses, plus the uncrushable specimens of
# Fig. 8b at one stress. Each confining stress is prepared once (`crumble run --prepare
# isotropic`: the specimen compressed at friction 0.01) and every case of that stress is sheared
# from the one prepared state (`crumble run --from`), the uncrushable ones with
# stage.shear.unbreakable_bonds = true.
#
#   validation/run_matrix.sh [--scene SCENE] [--out DIR] [--jobs N] [--frictions "0.2 0.4 0.6 0.8"]
#       [--stresses "400e3 600e3 800e3 1000e3"] [--uncrushable-stress 400e3|none]
#       [--set KEY=VALUE ...] [--crumble PATH] [--dry-run]
#   validation/run_matrix.sh [the same options] --one CASE     # run (or continue) one case
#
# Folders: DIR/prep_s<stress> (the prepared state, DIR/prep_s<stress>/prepared.bin), then
# DIR/s<stress>_mu<mu> and DIR/s<stress>_mu<mu>_uncrushable; the log of each is DIR/<name>.log.
# `--set` options go to every shearing case (not to the preparations), e.g. a shorter
# stage.shear.axial_strain. Order: the uncrushable stress first, its preparation, then its
# cases, while the other stresses are prepared on the free cores.
# Every run writes a checkpoint every 10 minutes of wall time; a stopped case (Ctrl-C, SIGTERM,
# a kill, a reboot) continues from its checkpoint next time (--resume), a completed one is never
# rerun. A case whose inputs changed (another scene file or options, or a preparation redone
# since it started) is refused with a message: remove its folder to rerun it. A case holds DIR/<name>.lock while it runs, so a second copy of this
# script on the same folder skips it instead of mixing two runs in one folder.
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

usage() { sed -n '2,24p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit "${1:-0}"; }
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
    --crumble) CRUMBLE=$2; shift 2 ;;
    --one) ONE=$2; shift 2 ;;
    --dry-run) DRY=1; shift ;;
    -h|--help) usage 0 ;;
    *) echo "run_matrix.sh: unknown argument '$1'" >&2; usage 2 ;;
  esac
done
[[ $JOBS =~ ^[1-9][0-9]*$ ]] || die "--jobs needs a positive integer, got '$JOBS'"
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
    ARGS=(--prepare isotropic --set "stage.isotropic.confining_stress=$stress" --set output.checkpoint_minutes=10)
  else
    ARGS=(--set "stage.isotropic.confining_stress=$stress" --set "stage.shear.confining_stress=$stress"
          --set "stage.shear.friction=$mu")
    [[ $breakable == true ]] || ARGS+=(--set stage.shear.unbreakable_bonds=true)
    ARGS+=("${EXTRA[@]}" --set output.checkpoint_minutes=10)
  fi
}

state() {  # completed | prepared | running | stopped (<why>) | waiting | missing
  local name=$1
  if finished "$name"; then [[ $name == prep_* ]] && echo prepared || echo completed
  elif busy "$name"; then echo running
  elif [[ -f $OUT/$name/checkpoint.bin ]]; then echo "stopped ($(status_of "$name" || true); continues from its checkpoint)"
  elif [[ -d $OUT/$name ]]; then echo "stopped before its first checkpoint (rerun from the start)"
  elif [[ $name != prep_* ]] && ! finished "prep_s$(awk '{print $2}' <<< "$JOB")"; then echo "waiting for its preparation"
  else echo missing; fi
}

# Runs (or continues) one job in the foreground; exit 0 when it is finished.
run_one() {
  job_of "$1" || die "no case '$1' in this matrix (cases: $(printf '%s ' "${JOBS_LIST[@]%% *}"))"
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
  if [[ -f $dir/checkpoint.bin ]]; then
    [[ -f $dir/inputs.txt ]] || printf '%s\n' "$inputs" > "$dir/inputs.txt"
    stdbuf -oL "$CRUMBLE" run "$SCENE_ARG" --resume "$dir" "${ARGS[@]}" >> "$OUT/$name.log" 2>&1 || return $?
  else
    rm -rf "${dir:?}"
    mkdir -p "$dir"
    printf '%s\n' "$inputs" > "$dir/inputs.txt"
    local from=()
    [[ $mu == - ]] || from=(--from "$prep/prepared.bin")
    stdbuf -oL "$CRUMBLE" run "$SCENE_ARG" --out "$dir" "${from[@]}" "${ARGS[@]}" > "$OUT/$name.log" 2>&1 || return $?
    printf '%s\n' "$inputs" > "$dir/inputs.txt"  # crumble created the folder anew
  fi
  finished "$name"
}

if [[ -n $ONE ]]; then run_one "$ONE"; exit $?; fi

hms() { awk -v s="$1" 'BEGIN {printf "%dh%02dm", s / 3600, (s % 3600) / 60}'; }

report() {  # the state of every job and what remains
  local j name todo=0 running=0
  echo "matrix: $SCENE_ARG -> $OUT (${#JOBS_LIST[@]} jobs: $(grep -c . <<< "$(printf '%s\n' "${JOBS_LIST[@]}" | grep '^prep_')") preparations and the cases sheared from them; $JOBS at a time)"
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
    "${BASH_SOURCE[0]}" --scene "$SCENE_ARG" --out "$OUT" --frictions "$FRICTIONS" --stresses "$STRESSES" \
      --uncrushable-stress "$UNC_STRESS" "${EXTRA[@]}" --crumble "$CRUMBLE" --one "$READY" &
    PID_JOB[$!]=$READY
    echo "started $READY (pid $!)"
  done
  ((${#PID_JOB[@]})) || break
  finish_one
done
report
((${#FAILED[@]} == 0))
