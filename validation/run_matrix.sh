#!/usr/bin/env bash
# The paper's test matrix (issue 6): 4 frictions x 4 confining stresses, plus the uncrushable
# specimens of Fig. 8b (unbreakable bonds) at one stress. One `crumble run` per case, N at a
# time; resumable: a case whose summary.json says "status": "completed" is never rerun, any
# other case folder is deleted and the case rerun from scratch.
#
#   validation/run_matrix.sh [--scene SCENE] [--out DIR] [--jobs N] [--frictions "0.2 0.4 0.6 0.8"]
#       [--stresses "400e3 600e3 800e3 1000e3"] [--uncrushable-stress 400e3|none]
#       [--crumble PATH] [--dry-run]
#
# Cases: DIR/s<stress>_mu<mu> (crushable) and DIR/s<stress>_mu<mu>_uncrushable; the log of each
# is DIR/<case>.log. The rows at the uncrushable stress run first (issue 6 asks for that row
# before the rest). --dry-run prints each case's state and the commands, and runs nothing.
# Stopping: Ctrl-C or SIGTERM is passed to the running cases, which finish their step, write
# their files (status "interrupted") and are rerun next time. A case holds DIR/<case>.lock while
# it runs, so a second copy of this script (or one started after this one was killed with
# SIGKILL, whose cases keep running) skips it instead of deleting a running case.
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

usage() { sed -n '2,17p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit "${1:-0}"; }
die() { echo "run_matrix.sh: $*" >&2; exit 2; }

while (($#)); do
  case $1 in
    --scene) SCENE=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --jobs) JOBS=$2; shift 2 ;;
    --frictions) FRICTIONS=$2; shift 2 ;;
    --stresses) STRESSES=$2; shift 2 ;;
    --uncrushable-stress) UNC_STRESS=$2; shift 2 ;;
    --crumble) CRUMBLE=$2; shift 2 ;;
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

# The case list, "name stress mu breakable": the uncrushable stress's row and its uncrushable
# runs first, then the other stresses in the order given.
CASES=()
ordered=()
for s in $STRESSES; do [[ $s == "$UNC_STRESS" ]] && ordered+=("$s"); done
for s in $STRESSES; do [[ $s == "$UNC_STRESS" ]] || ordered+=("$s"); done
for s in "${ordered[@]}"; do
  for mu in $FRICTIONS; do CASES+=("s${s}_mu${mu} $s $mu true"); done
  if [[ $s == "$UNC_STRESS" ]]; then
    for mu in $FRICTIONS; do CASES+=("s${s}_mu${mu}_uncrushable $s $mu false"); done
  fi
done
if [[ $UNC_STRESS != none ]] && [[ " $STRESSES " != *" $UNC_STRESS "* ]]; then
  for mu in $FRICTIONS; do CASES+=("s${UNC_STRESS}_mu${mu}_uncrushable $UNC_STRESS $mu false"); done
fi

completed() { grep -qs '"status": "completed"' "$OUT/$1/summary.json"; }
# Held by a running case (this script's or another's): flock -n fails while the lock is taken.
busy() { [[ -e $OUT/$1.lock ]] && ! flock -n "$OUT/$1.lock" true; }
json_number() { grep -o "\"$2\": [-0-9.eE+]*" "$1" | head -n1 | awk '{print $2}'; }

state() {  # completed | running | partial (<why>) | missing
  local name=$1 sj=$OUT/$1/summary.json
  if completed "$name"; then echo completed
  elif busy "$name"; then echo running
  elif [[ -f $sj ]]; then echo "partial ($(grep -o '"status": "[^"]*"' "$sj" | cut -d'"' -f4))"
  elif [[ -d $OUT/$name ]]; then echo "partial (no summary.json)"
  else echo missing; fi
}

command_of() {  # the crumble command of one case, as an array in CMD
  local name=$1 stress=$2 mu=$3 breakable=$4
  CMD=("$CRUMBLE" run "$SCENE_ARG" --out "$OUT/$name" --set "stage.shear.friction=$mu"
       --set "stage.isotropic.confining_stress=$stress" --set "stage.shear.confining_stress=$stress")
  [[ $breakable == true ]] || CMD+=(--set bond_material.pb.breakable=false)
}

# Seconds per case: the mean wall time of the completed cases in DIR; else, from running or
# stopped cases' logs, the isotropic time (its last progress line: steps / rate) plus the shear
# time (elapsed steps / rate + the "s left" crumble prints); else unknown.
per_case_seconds() {
  local walls=() c name
  for c in "${CASES[@]}"; do
    name=${c%% *}
    completed "$name" && walls+=("$(json_number "$OUT/$name/summary.json" wall_seconds)")
  done
  if ((${#walls[@]})); then
    printf '%s\n' "${walls[@]}" | awk '{s += $1} END {printf "%.0f completed-case mean\n", s / NR}'
    return
  fi
  local logs=()
  for c in "${CASES[@]}"; do name=${c%% *}; [[ -f $OUT/$name.log ]] && logs+=("$OUT/$name.log"); done
  ((${#logs[@]})) || { echo "unknown"; return; }
  awk '/^\[isotropic\] step/ {iso[FILENAME] = $3 / $4}
       /^\[shear\] step .* s left/ {for (i = 1; i <= NF; i++) if ($i == "left") left = $(i - 2);
                                     sh[FILENAME] = $3 / $4 + left}
       END {for (f in sh) {s += sh[f] + iso[f]; n++}
            if (n) printf "%.0f estimated from %d log(s)\n", s / n, n; else print "unknown"}' \
      FS='[ ,]+' "${logs[@]}"
}

hms() { awk -v s="$1" 'BEGIN {printf "%dh%02dm", s / 3600, (s % 3600) / 60}'; }

report() {  # the state of every case, what remains, and the estimate
  local c name todo=0 running=0 est
  echo "matrix: $SCENE_ARG -> $OUT (${#CASES[@]} cases, $JOBS jobs)"
  for c in "${CASES[@]}"; do
    name=${c%% *}
    local st; st=$(state "$name")
    printf '  %-28s %s\n' "$name" "$st"
    [[ $st == running ]] && running=$((running + 1))
    [[ $st == completed || $st == running ]] || todo=$((todo + 1))
  done
  est=$(per_case_seconds)
  if [[ $est == unknown ]]; then
    echo "remaining: $todo case(s) to run, $running running; no time estimate yet (none completed, no shear progress line logged)"
  else
    local sec=${est%% *} waves=$(((todo + JOBS - 1) / JOBS))
    echo "remaining: $todo case(s) to run, $running running; about $(hms "$sec") per case (${est#* }), so about" \
         "$(hms $((waves * sec))) of wall time in $waves round(s) of $JOBS job(s)"
  fi
}

if ((DRY)); then
  report
  echo "commands (run from $REPO, each with stdout and stderr to DIR/<case>.log):"
  for c in "${CASES[@]}"; do
    read -r name stress mu breakable <<< "$c"
    st=$(state "$name")
    [[ $st == completed ]] && { echo "  # $name: completed, not rerun"; continue; }
    [[ $st == running ]] && { echo "  # $name: running elsewhere, skipped"; continue; }
    command_of "$name" "$stress" "$mu" "$breakable"
    [[ $st == missing ]] || echo "  rm -rf $OUT/$name   # $st: rerun from scratch"
    echo "  ${CMD[*]} > $OUT/$name.log 2>&1"
  done
  exit 0
fi

report
declare -A PID_CASE=()
stop() {
  echo "run_matrix.sh: stopping ${#PID_CASE[@]} running case(s)" >&2
  ((${#PID_CASE[@]})) && kill -TERM "${!PID_CASE[@]}" 2>/dev/null || true
  wait || true
  report
  exit 130
}
trap stop INT TERM

finish_one() {  # wait for any case to end and say how it ended
  local pid rc=0
  wait -n -p pid || rc=$?
  [[ -n ${pid:-} ]] || return 0
  local name=${PID_CASE[$pid]}
  unset "PID_CASE[$pid]"
  if completed "$name"; then
    echo "finished $name in $(hms "$(json_number "$OUT/$name/summary.json" wall_seconds)")"
  elif ((rc == 75)); then echo "skipped $name: running elsewhere"
  else echo "FAILED $name (exit $rc): see $OUT/$name.log"; fi
}

for c in "${CASES[@]}"; do
  read -r name stress mu breakable <<< "$c"
  completed "$name" && continue
  while ((${#PID_CASE[@]} >= JOBS)); do finish_one; done
  command_of "$name" "$stress" "$mu" "$breakable"
  # The subshell takes the case's lock (fd 9, inherited by crumble through exec, so the lock
  # lives exactly as long as the run), clears what a stopped run left and becomes crumble.
  (
    exec 9> "$OUT/$name.lock"
    flock -n 9 || exit 75
    completed "$name" && exit 0
    rm -rf "${OUT:?}/$name"
    cd "$REPO"
    exec stdbuf -oL "${CMD[@]}" > "$OUT/$name.log" 2>&1
  ) &
  PID_CASE[$!]=$name
  echo "started $name (pid $!)"
done
while ((${#PID_CASE[@]})); do finish_one; done
report
