#!/usr/bin/env bash
# What the paper leaves unstated, one reading at a time: the full specimen at 400 kPa, mu 0.4 and
# 0.8, sheared to 10% axial strain, against the matrix's cases of the same frictions.
#   platen_0.025   0.025 m/s per platen (the paper's 0.05 m/s read as the closing speed of two)
#   intra_0.5      friction 0.5 between balls of one agglomerate (its Table 1's ball friction),
#                  mu between agglomerates
#   damping_0.3    local damping 0.3 in shearing instead of 0.7
#   looser         a looser specimen: prepared at friction 0.2 instead of 0.01
# The first three shear from the matrix's prepared state (--matrix DIR, its prep_s400e3); the
# last prepares its own.
#
#   validation/sensitivity.sh --matrix DIR [--out DIR] [--readings "platen_0.025 ..."]
#       [--jobs N] [--crumble PATH] [--dry-run]
#
# Each reading is a validation/run_matrix.sh matrix of its own in OUT/<reading>, resumable the
# same way (a stopped case continues from its checkpoint, a completed one is never rerun).
# Then `validation/sensitivity_report.py OUT MATRIX_DIR` tabulates each reading against the
# matrix case it varies (validation/sensitivity/README.md).
set -euo pipefail

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
MATRIX=""
OUT=$REPO/out/sensitivity
READINGS="platen_0.025 intra_0.5 damping_0.3 looser"
JOBS=$(nproc)
CRUMBLE=${CRUMBLE:-$REPO/build/bin/crumble}
DRY=()

usage() { sed -n '2,18p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit "${1:-0}"; }
die() { echo "sensitivity.sh: $*" >&2; exit 2; }

while (($#)); do
  case $1 in
    --matrix) MATRIX=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --readings) READINGS=$2; shift 2 ;;
    --jobs) JOBS=$2; shift 2 ;;
    --crumble) CRUMBLE=$2; shift 2 ;;
    --dry-run) DRY=(--dry-run); shift ;;
    -h|--help) usage 0 ;;
    *) echo "sensitivity.sh: unknown argument '$1'" >&2; usage 2 ;;
  esac
done
[[ -n $MATRIX ]] || die "--matrix DIR is needed: the validation/run_matrix.sh folder whose prep_s400e3 the readings shear from"
OUT=$(realpath -m "$OUT")

for reading in $READINGS; do
  common=(--out "$OUT/$reading" --stresses 400e3 --frictions "0.4 0.8" --uncrushable-stress none
          --set stage.shear.axial_strain=0.10 --jobs "$JOBS" --crumble "$CRUMBLE" "${DRY[@]}")
  case $reading in
    platen_0.025) own=(--preparations "$MATRIX" --set stage.shear.platen_velocity=0.025) ;;
    intra_0.5) own=(--preparations "$MATRIX" --set stage.shear.intra_friction=0.5) ;;
    damping_0.3) own=(--preparations "$MATRIX" --set stage.shear.local_damping=0.3) ;;
    looser) own=(--prep-set stage.isotropic.friction=0.2) ;;
    *) die "unknown reading '$reading' (readings: platen_0.025 intra_0.5 damping_0.3 looser)" ;;
  esac
  echo "== $reading"
  "$REPO/validation/run_matrix.sh" "${common[@]}" "${own[@]}"
done
