#!/bin/sh
# ctest "figures": viz/figures.py on two synthetic run folders (tests/viz/data/make_runs.py).
#   test_figures.sh SOURCE_DIR WORK_DIR
# Checks: all seven PNGs written and listed, each a PNG that is not blank and has coloured
# (data) pixels; both runs' colours drawn in fig5 (and, as a check of the check, the second
# colour absent when only one run is given); only the chosen stage's rows are read; labels from
# summary.json or the folder name; a folder without history.csv exits 1 naming the folder; a
# run without psd.csv skips fig4 only.
set -eu
SRC=$1
WORK=$2
PY=/usr/bin/python3  # Debian's interpreter: it sees python3-matplotlib (installed by tools/install-deps.sh)
FIG="$SRC/viz/figures.py"
PYTHONDONTWRITEBYTECODE=1  # importing figures.py must not leave viz/__pycache__ in the source tree
export PYTHONDONTWRITEBYTECODE

fail() { echo "FAIL: $*" >&2; exit 1; }

rm -rf "$WORK"
mkdir -p "$WORK"
"$PY" "$SRC/tests/viz/data/make_runs.py" "$WORK/runs"
A="$WORK/runs/run_a"
B="$WORK/runs/run_b"
ALL="fig3_stress_strain fig4_psd fig5_bond_broken_ratio fig6_breakage_index fig7_energy
fig8_friction_dissipation fig9_friction_vs_Bb"

# 1. Two runs plus an uncrushable run: every figure written and printed.
"$PY" "$FIG" "$A" "$B" --out "$WORK/two" --uncrushable "$A" >"$WORK/two.out" 2>"$WORK/two.err" ||
  fail "figures.py on two runs exited non-zero: $(cat "$WORK/two.err")"
for f in $ALL; do
  [ -s "$WORK/two/$f.png" ] || fail "$f.png not written"
  grep -q "$f.png" "$WORK/two.out" || fail "$f.png not in the printed list"
done

# 2. One run only: used below to show that the colour check can fail.
"$PY" "$FIG" "$A" --out "$WORK/one" >/dev/null 2>"$WORK/one.err" ||
  fail "figures.py on one run exited non-zero: $(cat "$WORK/one.err")"

# 3. Image checks, stage selection and labels.
"$PY" - "$SRC" "$WORK" $ALL <<'EOF' || fail "image or data checks (see above)"
import os, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.image as mpimg
import numpy as np
from matplotlib.colors import to_rgb

src, work, names = sys.argv[1], sys.argv[2], sys.argv[3:]
sys.path.insert(0, os.path.join(src, "viz"))
import figures
bad = []

def check(ok, msg):
    if not ok:
        bad.append(msg)

def pixels(path):
    with open(path, "rb") as f:
        check(f.read(8) == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG (magic bytes)")
    return mpimg.imread(path)[..., :3]

def count_colour(img, colour):
    # 0.02 per channel: PNG stores 8 bits (1/255 = 0.004); line centres (1.8 pt = 3 px at
    # 120 dpi) are drawn in the pure colour, only their anti-aliased edges blend with white.
    return int(np.all(np.abs(img - np.array(to_rgb(colour))) < 0.02, axis=-1).sum())

for name in names:
    img = pixels(os.path.join(work, "two", name + ".png"))
    nonwhite = np.any(img < 0.98, axis=-1).mean()
    check(nonwhite > 0.02, f"{name}: only {100 * nonwhite:.2f} % non-white pixels")
    # Axes, ticks and text are grey or black; data curves are coloured (channel spread > 0.2).
    coloured = int((img.max(axis=-1) - img.min(axis=-1) > 0.2).sum())
    check(coloured > 500, f"{name}: only {coloured} coloured pixels (no curves drawn?)")

# A legend sample is ~30 x 3 px = 90 px; over 200 px of a colour means its curve is drawn.
c0, c1 = figures.plt.rcParams["axes.prop_cycle"].by_key()["color"][:2]
two = pixels(os.path.join(work, "two", "fig5_bond_broken_ratio.png"))
one = pixels(os.path.join(work, "one", "fig5_bond_broken_ratio.png"))
for tag, img, colour, lo, hi in [("two runs", two, c0, 200, None), ("two runs", two, c1, 200, None),
                                 ("one run", one, c0, 200, None), ("one run", one, c1, None, 20)]:
    n = count_colour(img, colour)
    check((lo is None or n > lo) and (hi is None or n < hi),
          f"fig5 ({tag}): {n} pixels of colour {colour}, expected {'> %d' % lo if lo else '< %d' % hi}")

# make_runs.py writes 4 isotropic rows (q = 1 MPa) then 21 shear rows (q <= 800 kPa).
run = figures.load_run(os.path.join(work, "runs", "run_a"), None, "shear")
check(run.stage == "shear" and len(run.cols["q"]) == 21 and run.cols["q"].max() < 1e6,
      f"stage 'shear': got stage {run.stage}, {len(run.cols['q'])} rows")
check(run.label == r"$\mu$ = 0.2", f"run_a label from summary.json: {run.label!r}")
iso = figures.load_run(os.path.join(work, "runs", "run_a"), None, "isotropic")
check(iso.stage == "isotropic" and len(iso.cols["q"]) == 4, "stage 'isotropic' not 4 rows")
other = figures.load_run(os.path.join(work, "runs", "run_b"), "given", "no-such-stage")
check(other.stage == "shear" and other.label == "given", "fallback to the last stage / --labels")
check(figures.load_run(os.path.join(work, "runs", "run_b"), None, "shear").label == "run_b",
      "run_b (no friction in summary.json) not labelled by its folder name")
check(len(run.psd) == 3 and [s for s, _, _ in run.psd] == [0.0, 0.05, 0.10],
      "psd.csv snapshots not read as 0, 5, 10 %")
check(figures.energy_unit([np.array([0.165])]) == (1e3, "mJ"), "0.165 J not shown in mJ")
for msg in bad:
    print("FAIL:", msg, file=sys.stderr)
sys.exit(1 if bad else 0)
EOF

# 4. A folder without history.csv: exit 1 and a message naming the folder.
mkdir -p "$WORK/runs/empty_run"
if "$PY" "$FIG" "$A" "$WORK/runs/empty_run" --out "$WORK/bad" >/dev/null 2>"$WORK/bad.err"; then
  fail "a run folder without history.csv was accepted"
else
  [ $? -eq 1 ] || fail "a run folder without history.csv: exit code is not 1"
fi
grep -q "empty_run" "$WORK/bad.err" || fail "the error does not name the folder: $(cat "$WORK/bad.err")"
grep -q "history.csv" "$WORK/bad.err" || fail "the error does not name history.csv"

# 5. A run without psd.csv: fig4 skipped with a message, the others written, exit 0.
cp -r "$A" "$WORK/runs/no_psd"
rm "$WORK/runs/no_psd/psd.csv"
"$PY" "$FIG" "$WORK/runs/no_psd" --out "$WORK/nopsd" >/dev/null 2>"$WORK/nopsd.err" ||
  fail "a run without psd.csv exited non-zero"
[ ! -e "$WORK/nopsd/fig4_psd.png" ] || fail "fig4 written without psd.csv"
grep -q "psd.csv" "$WORK/nopsd.err" || fail "no message about the missing psd.csv"
for f in $ALL; do
  [ "$f" = fig4_psd ] || [ -s "$WORK/nopsd/$f.png" ] || fail "$f.png not written without psd.csv"
done

# 6. Wrong number of --labels: a usage error (argparse exits 2).
if "$PY" "$FIG" "$A" "$B" --labels only-one --out "$WORK/lab" >/dev/null 2>&1; then
  fail "two runs with one label were accepted"
fi

echo "figures: all checks passed"
