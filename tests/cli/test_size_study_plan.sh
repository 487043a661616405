#!/bin/sh
# ctest "size_study_plan": validation/size_study.sh --dry-run names the cases it would run (no
# crumble is run): three seeds of each size but one seed of the largest of several, every seed
# of a size given alone, a --tag's own folders, a completed case left out, and the size's cube
# edge and platen speed (the full specimen's void ratio and strain rate).
#   test_size_study_plan.sh SOURCE_DIR WORK_DIR
set -eu
SRC=$1
WORK=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$WORK"
mkdir -p "$WORK/n40_seed2"
echo '{"status": "completed"}' > "$WORK/n40_seed2/summary.json"
plan() { "$SRC/validation/size_study.sh" --out "$WORK" --crumble /nonexistent --dry-run "$@" |
           grep -o -- "--out $WORK/n[0-9]*_seed[0-9a-z_]*" | sed 's|.*/||' | sort | tr '\n' ' '; }
all=$(plan)
[ "$all" = "n140_seed1 n140_seed2 n140_seed3 n281_seed1 n40_seed1 n40_seed3 " ] ||
  fail "sizes 40 140 281: planned '$all'"
one=$(plan --sizes 140)
[ "$one" = "n140_seed1 n140_seed2 n140_seed3 " ] || fail "--sizes 140 alone: planned '$one'"
tagged=$(plan --sizes 140 --set stage.isotropic.servo_max_speed=1.0 --tag fast)
[ "$tagged" = "n140_seed1_fast n140_seed2_fast n140_seed3_fast " ] || fail "--tag fast: planned '$tagged'"
# 140 agglomerates: (140/562)^(1/3) = 0.629212, so the edge is 18.8764 mm and the platen
# 0.05 m/s x 0.629212 = 0.0314606 m/s.
line=$("$SRC/validation/size_study.sh" --out "$WORK" --crumble /nonexistent --dry-run --sizes 140 | head -n 1)
echo "$line" | grep -q "specimen.box=\[0.0188764, 0.0188764, 0.0188764\]" || fail "n140 edge: $line"
echo "$line" | grep -q "stage.shear.platen_velocity=0.0314606" || fail "n140 platen speed: $line"
echo "size_study_plan: the planned cases, the single size's seeds, the tag and the n140 cube are as intended"
