#!/bin/sh
# ctest "run_matrix_status": validation/run_matrix.sh --dry-run names each job's state from its
# folder alone (no crumble is run): a finished preparation, a completed case, a case stopped
# with a summary (its status given), one killed before writing any summary, one stopped before
# its first checkpoint, and the cases of a stress whose preparation is missing.
#   test_run_matrix_status.sh SOURCE_DIR WORK_DIR
set -eu
SRC=$1
WORK=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$WORK"
OUT=$WORK/matrix
mkdir -p "$OUT/prep_s400e3" "$OUT/s400e3_mu0.2" "$OUT/s400e3_mu0.4" "$OUT/s400e3_mu0.6" "$OUT/s400e3_mu0.8"
echo '{"status": "prepared"}' > "$OUT/prep_s400e3/summary.json"
: > "$OUT/prep_s400e3/prepared.bin"
echo '{"status": "completed"}' > "$OUT/s400e3_mu0.2/summary.json"
echo '{"status": "interrupted"}' > "$OUT/s400e3_mu0.4/summary.json"
: > "$OUT/s400e3_mu0.4/checkpoint.bin"
: > "$OUT/s400e3_mu0.6/checkpoint.bin"  # killed: a checkpoint, no summary
"$SRC/validation/run_matrix.sh" --out "$OUT" --stresses "400e3 600e3" --uncrushable-stress none \
  --dry-run > "$WORK/out.txt" 2>&1 || fail "run_matrix.sh --dry-run exited non-zero: $(cat "$WORK/out.txt")"
expect() {  # job, state
  grep -q "^  $1 *$2\$" "$WORK/out.txt" || fail "$1 is not shown as '$2':
$(cat "$WORK/out.txt")"
}
expect prep_s400e3 "prepared in .*"
expect s400e3_mu0.2 "completed in .*"
expect s400e3_mu0.4 "stopped (interrupted; continues from its checkpoint)"
expect s400e3_mu0.6 "stopped (killed before its summary was written; continues from its checkpoint)"
expect s400e3_mu0.8 "stopped before its first checkpoint (rerun from the start)"
expect prep_s600e3 "missing"
expect s600e3_mu0.2 "waiting for its preparation"
echo "run_matrix_status: every state named from the folders"
