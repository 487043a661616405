#!/usr/bin/env bash
# How large must a specimen be? The paper's case (400 kPa, mu 0.4, the preparation of
# scenes/paper_triaxial.toml) on smaller cubes of the same void ratio, one case after another.
# The cube edge scales as (N / 562)^(1/3) x 30 mm and the platen speed with it, so every size is
# sheared at the same axial strain rate as the full specimen (3.33 1/s at 0.05 m/s per platen).
#
#   validation/size_study.sh [--out DIR] [--sizes "40 140 281"] [--seeds "1 2 3"]
#       [--seeds-of-largest "1"] [--set KEY=VALUE ...] [--tag TAG] [--crumble PATH] [--dry-run]
#
# Case folders DIR/n<N>_seed<S>, logs DIR/n<N>_seed<S>.log. `--set` options go to every case
# after the size's own (another preparation, say); with them give a --tag, which names the
# folders n<N>_seed<S>_<TAG> so the study's own cases stay apart. Resumable: a completed case
# is never rerun, a case with a checkpoint continues from it (--resume), any other is run from
# scratch.
# Of several sizes, the largest runs only the seeds of --seeds-of-largest (it costs half a full
# case); a single size (--sizes 140, to compare two preparations, say) runs every --seeds.
set -euo pipefail

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
OUT=$REPO/out/size_study
SIZES="40 140 281"
SEEDS="1 2 3"
SEEDS_LARGEST="1"
CRUMBLE=${CRUMBLE:-$REPO/build/bin/crumble}
DRY=0
EXTRA=()
TAG=""

usage() { sed -n '2,15p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit "${1:-0}"; }
die() { echo "size_study.sh: $*" >&2; exit 2; }

while (($#)); do
  case $1 in
    --out) OUT=$2; shift 2 ;;
    --sizes) SIZES=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    --seeds-of-largest) SEEDS_LARGEST=$2; shift 2 ;;
    --set) EXTRA+=(--set "$2"); shift 2 ;;
    --tag) TAG=$2; shift 2 ;;
    --crumble) CRUMBLE=$2; shift 2 ;;
    --dry-run) DRY=1; shift ;;
    -h|--help) usage 0 ;;
    *) echo "size_study.sh: unknown argument '$1'" >&2; usage 2 ;;
  esac
done
for n in $SIZES; do [[ $n =~ ^[1-9][0-9]*$ ]] || die "--sizes needs positive integers, got '$n'"; done
[[ -z $TAG || $TAG =~ ^[A-Za-z0-9.]+$ ]] || die "--tag takes letters, digits and dots, got '$TAG'"
((${#EXTRA[@]} == 0)) || [[ -n $TAG ]] || die "--set needs a --tag, so these cases do not take the study's folders"
[[ -e $CRUMBLE ]] && CRUMBLE=$(realpath "$CRUMBLE")
OUT=$(realpath -m "$OUT")
((DRY)) || { [[ -x $CRUMBLE ]] || die "no crumble binary at '$CRUMBLE' (build it, or pass --crumble PATH)"; mkdir -p "$OUT"; }

largest=$(printf '%s\n' $SIZES | sort -n | tail -n1)
(($(wc -w <<< "$SIZES") > 1)) || largest=none
completed() { grep -qs '"status": "completed"' "$OUT/$1/summary.json"; }

for n in $SIZES; do
  seeds=$SEEDS
  [[ $n == "$largest" ]] && seeds=$SEEDS_LARGEST
  # Cube edge (m) and platen speed (m/s) for the same void ratio and strain rate as 562 in 30 mm.
  read -r edge speed < <(awk -v n="$n" 'BEGIN {e = 0.03 * (n / 562) ^ (1 / 3); printf "%.6g %.6g\n", e, 0.05 * e / 0.03}')
  for seed in $seeds; do
    name=n${n}_seed${seed}${TAG:+_$TAG}
    sets=(--set "specimen.agglomerates=$n" --set "specimen.box=[$edge, $edge, $edge]" --set "run.seed=$seed"
          --set "stage.shear.platen_velocity=$speed" --set output.checkpoint_minutes=10 "${EXTRA[@]}")
    if completed "$name"; then echo "$name: completed"; continue; fi
    if [[ -f $OUT/$name/checkpoint.bin ]]; then mode=(--resume "$OUT/$name"); what="resumed"
    else mode=(--out "$OUT/$name"); what="started"; fi
    if ((DRY)); then echo "  (cd $REPO && $CRUMBLE run scenes/paper_triaxial.toml ${mode[*]} ${sets[*]})"; continue; fi
    [[ $what == started ]] && rm -rf "${OUT:?}/$name"
    echo "$name: $what (edge $edge m, platen $speed m/s)"
    (cd "$REPO" && "$CRUMBLE" run scenes/paper_triaxial.toml "${mode[@]}" "${sets[@]}") >> "$OUT/$name.log" 2>&1 ||
      { echo "$name: FAILED, see $OUT/$name.log"; exit 1; }
    echo "$name: completed"
  done
done
