#!/usr/bin/env bash
# SIGKILL at random moments: one run of a scene (default scenes/small_triaxial.toml, the whole
# test: isotropic compression and shearing) is killed with SIGKILL N times (default 20), each
# time at a random moment, and each kill is followed by `crumble run --resume`. After every
# kill the files on disk must be a byte prefix of the uninterrupted run's (no row lost, garbled
# or written twice), and at the end the state hash (summary.json), history.csv, breaks.csv,
# psd.csv and final.csv must equal the uninterrupted run's.
#
#   tools/kill-resume-test.sh [--kills N] [--seed S] [--scene SCENE] [--set KEY=VALUE ...]
#       [--crumble PATH] [--work DIR]
#
# The run checkpoints every 400 steps (output.checkpoint_every), so a kill loses at most that
# much work. The moments are N steps drawn uniformly between 2% and 95% of the uninterrupted
# run's last history row, in increasing order: kill k comes as soon as the killed run's
# history.csv reaches step k (wherever the run then is: stepping, writing a row or a checkpoint,
# or still starting), so they spread over the whole run whatever the load of the machine. A run
# killed before its first checkpoint starts again from the scene. The steps come from bash's
# RANDOM seeded with --seed (default: the time), printed so that a failure can be replayed.
# Exit 0 when all checks pass, 1 otherwise.
set -u
REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
KILLS=20
SEED=$(date +%s)
SCENE=$REPO/scenes/small_triaxial.toml
CRUMBLE=$REPO/build/bin/crumble
WORK=$REPO/build/kill-resume-test
SETS=()
usage() { sed -n '2,20p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit "${1:-0}"; }
die() { echo "kill-resume-test.sh: $*" >&2; exit 2; }
while (($#)); do
  case $1 in
    --kills) KILLS=$2; shift 2 ;;
    --seed) SEED=$2; shift 2 ;;
    --scene) SCENE=$2; shift 2 ;;
    --set) SETS+=(--set "$2"); shift 2 ;;
    --crumble) CRUMBLE=$2; shift 2 ;;
    --work) WORK=$2; shift 2 ;;
    -h|--help) usage 0 ;;
    *) echo "kill-resume-test.sh: unknown argument '$1'" >&2; usage 2 ;;
  esac
done
[[ $KILLS =~ ^[1-9][0-9]*$ ]] || die "--kills needs a positive integer, got '$KILLS'"
[[ $SEED =~ ^[0-9]+$ ]] || die "--seed needs a non-negative integer, got '$SEED'"
[[ -x $CRUMBLE ]] || die "no crumble binary at '$CRUMBLE' (build it, or pass --crumble PATH)"
[[ -f $SCENE ]] || die "scene '$SCENE' not found"
SETS+=(--set output.checkpoint_every=400)
fail() { echo "FAIL: $*"; exit 1; }
state_hash() { sed -n 's/.*"state_hash": "\([0-9a-f]*\)".*/\1/p' "$1/summary.json" 2>/dev/null; }
rm -rf "$WORK"; mkdir -p "$WORK"
files=(history.csv breaks.csv psd.csv final.csv)

"$CRUMBLE" run "$SCENE" --out "$WORK/straight" "${SETS[@]}" > "$WORK/straight.log" 2>&1 || fail "the uninterrupted run failed: $(tail -3 "$WORK/straight.log")"
want=$(state_hash "$WORK/straight")
[[ -n $want ]] || fail "no state hash in the uninterrupted run's summary"
# The step of the last row of a history.csv (first column; a row being written reads smaller).
last_step() { tail -n 1 "$1/history.csv" 2>/dev/null | cut -d, -f1; }
total=$(last_step "$WORK/straight")
RANDOM=$SEED
targets=()
for ((k = 0; k < KILLS; k++)); do targets+=("$(awk -v r="$RANDOM" -v t="$total" 'BEGIN {printf "%d", t * (0.02 + 0.93 * r / 32767)}')"); done
mapfile -t targets < <(printf '%s\n' "${targets[@]}" | sort -n)
echo "kill-resume-test: uninterrupted run of $total steps, state hash $want; $KILLS kills, seed $SEED, at steps ${targets[*]}"

# Is every file of the killed run a byte prefix of the uninterrupted run's?
prefix_ok() {
  local f n
  for f in history.csv breaks.csv psd.csv; do
    [[ -f $WORK/killed/$f ]] || continue
    n=$(stat -c %s "$WORK/killed/$f")
    cmp -s -n "$n" "$WORK/killed/$f" "$WORK/straight/$f" || { echo "$f"; return 1; }
  done
}

kills=0 fresh=0 prefix=0
while ((kills < KILLS)); do
  if [[ -f $WORK/killed/checkpoint.bin ]]; then
    "$CRUMBLE" run "$SCENE" --resume "$WORK/killed" "${SETS[@]}" >> "$WORK/killed.log" 2>&1 &
  else
    ((kills == 0)) || fresh=$((fresh + 1))
    rm -rf "$WORK/killed"
    "$CRUMBLE" run "$SCENE" --out "$WORK/killed" "${SETS[@]}" >> "$WORK/killed.log" 2>&1 &
  fi
  pid=$!
  target=${targets[kills]}
  until s=$(last_step "$WORK/killed"); [[ $s =~ ^[0-9]+$ ]] && ((s >= target)); do
    kill -0 "$pid" 2>/dev/null || { wait "$pid"; fail "the run ended before step $target (kill $((kills + 1))): $(tail -2 "$WORK/killed.log")"; }
    sleep 0.05
  done
  kill -KILL "$pid"; wait "$pid" 2>/dev/null
  kills=$((kills + 1))
  if bad=$(prefix_ok); then prefix=$((prefix + 1)); else fail "after kill $kills (step $target) $bad is not a prefix of the uninterrupted run's"; fi
  echo "  kill $kills at step $target: files a prefix of the uninterrupted run's"
done
"$CRUMBLE" run "$SCENE" --resume "$WORK/killed" "${SETS[@]}" >> "$WORK/killed.log" 2>&1 || fail "the last resume failed: $(tail -3 "$WORK/killed.log")"
[[ $(state_hash "$WORK/killed") == "$want" ]] || fail "state hash $(state_hash "$WORK/killed") after $kills kills, uninterrupted $want"
for f in "${files[@]}"; do cmp -s "$WORK/straight/$f" "$WORK/killed/$f" || fail "$f differs after $kills kills and resumes"; done
echo "kill-resume-test: $kills of $KILLS kills followed by --resume left files that are a prefix of the uninterrupted run's ($prefix of $kills) and the run ended bit-identical (state hash $want, ${files[*]}); $fresh restart(s) from the scene before a first checkpoint"
