#!/usr/bin/python3
"""validation/sensitivity_report.py on readings made from a committed case of
validation/small_matrix (s400e3_mu0.4): a reading identical to the matrix case shows no change,
one whose q is 10% higher in every shear row shows +10.0% on peak q and no other change, and a
reading case without a finished matrix case is listed as missing, not compared; each reading and
the matrix are judged on claims 3 and 4 to 10% alike when their rows are alike; a final.csv gives
the void ratio after preparation.

    test_sensitivity_report.py SOURCE_DIR WORK_DIR
"""
import csv
import gzip
import math
import os
import shutil
import tomllib

import case_copies
import script_test

src, work = script_test.start()
fail = script_test.fail
import sensitivity_report  # noqa: E402


matrix = os.path.join(src, "validation", "small_matrix")
case = "s400e3_mu0.4"
sens, out = os.path.join(work, "sens"), os.path.join(work, "out")


def reading(name, case_name, q_factor):
    """SENS/<name>/<case_name>: the committed case, its shear rows' q times q_factor."""
    case_copies.copy_case(os.path.join(matrix, case), os.path.join(sens, name, case_name), q_factor)


reading("same", case, 1.0)
reading("stronger", case, 1.1)
# A final.csv gives the balls' volume (here two balls of 1 mm): the void ratio after preparation
# is then the box shortened by the isotropic volumetric strain over it, less one.
with open(os.path.join(sens, "same", case, "final.csv"), "w") as f:
    f.write("id,x,y,z,r,vx,vy,vz,wx,wy,wz,fragment\n0,0,0,0,0.001,0,0,0,0,0,0,0\n1,0,0,0,0.001,0,0,0,0,0,0,1\n")
reading("same", "s400e3_mu0.3", 1.0)  # no such matrix case
# A reading shears from the matrix's preparation through a link (run_matrix.sh --preparations):
# it stays where it was made and is not copied with the reading.
prep = os.path.join(work, "matrix_prep")
shutil.copytree(os.path.join(matrix, "prep_s400e3"), prep)
open(os.path.join(prep, "prepared.bin"), "wb").close()
os.symlink(prep, os.path.join(sens, "same", "prep_s400e3"))
sensitivity_report.main([sens, matrix, "--out", out])
if os.path.exists(os.path.join(out, "same", "prep_s400e3")):
    fail("the reading's linked preparation was copied")

with open(os.path.join(out, "README.md")) as f:
    text = f.read()
rows = {tuple(c.strip() for c in line.split("|")[1:3]): [c.strip() for c in line.split("|")[3:-1]]
        for line in text.splitlines() if line.startswith("| same") or line.startswith("| stronger")}
same, stronger = rows.get(("same", case)), rows.get(("stronger", case))
if same is None or stronger is None:
    fail(f"rows missing: {sorted(rows)}")
for label, cell in zip([m[0] for m in sensitivity_report.MEASURES], same):
    if not (cell.endswith("(+0.0%)") or cell.endswith("(+0 pp)") or cell.endswith("(-)")):
        fail(f"identical reading changes {label}: {cell}")
if not stronger[0].endswith("(+10.0%)"):
    fail(f"q 10% higher gives peak q {stronger[0]}")
for label, cell in list(zip([m[0] for m in sensitivity_report.MEASURES], stronger))[1:]:
    if not (cell.endswith("(+0.0%)") or cell.endswith("(+0 pp)") or cell.endswith("(-)")):
        fail(f"a change of q alone changes {label}: {cell}")
with gzip.open(os.path.join(matrix, case, "history.csv.gz"), "rt", newline="") as f:
    iso = [r for r in csv.DictReader(f) if r["stage"] == "isotropic"]
with open(os.path.join(src, "scenes", "small_triaxial.toml"), "rb") as f:
    box = tomllib.load(f)["specimen"]["box"]
e = box[0] * box[1] * box[2] * (1 - float(iso[-1]["volumetric_strain"])) / (2 * 4 / 3 * math.pi * 1e-9) - 1
if same[-1] != f"{e:.4g} -> {e:.4g}":
    fail(f"void ratio after preparation {same[-1]}, expected {e:.4g} -> {e:.4g}")
if "same/s400e3_mu0.3" not in text or ("same", "s400e3_mu0.3") in rows:
    fail("the reading without a matrix case is not listed as missing")
# Claims 3 and 4 to 10%: the identical reading is judged as the matrix is; a uniform change of q
# changes neither verdict.
claims = text.split("## Claims 3 and 4", 1)[1].split("\n## ", 1)[0]
judged = {line.split(" (")[0][2:]: line.split("): ", 1)[1] for line in claims.splitlines() if line.startswith("- ")}
if set(judged) != {"the matrix", "same", "stronger"}:
    fail(f"claims 3 and 4 judged for {sorted(judged)}")
if not (judged["same"] == judged["stronger"] == judged["the matrix"]):
    fail(f"verdicts differ: {judged}")
if "claim 3 " not in judged["same"] or "claim 4 " not in judged["same"]:
    fail(f"no verdict on claims 3 and 4: {judged['same']}")
print("sensitivity_report: no change, +10% peak q and a missing matrix case all reported; claims 3 and 4 judged")
