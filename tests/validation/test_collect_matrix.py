#!/usr/bin/python3
"""validation/collect_matrix.py on a runs folder laid out as validation/run_matrix.sh leaves it
(made from two committed cases of validation/small_matrix and their preparation):

- every finished case is copied: history.csv and breaks.csv gzipped byte for byte, inputs.txt
  and psd.csv as they are, and summary.json with the prepared state's absolute path made relative
  to the runs folder (the repository must not hold the paths of the machine that ran it);
- a case still running (no "completed" status) is not copied;
- the table has one row per finished case, whose peak q is the largest of the running mean of q
  over +-0.25% axial strain, computed here from the shear rows of history.csv;
- a preparation redone with another file hash keeps the summary it replaces, report.py's
  prepared_states maps both file hashes to the state, and the table gives each case the wall
  time of the preparation it was sheared from.

    test_collect_matrix.py SOURCE_DIR WORK_DIR
"""
import csv
import gzip
import json
import os
import shutil
import sys

import numpy as np

import script_test

src, work = script_test.start()
fail = script_test.fail
import collect_matrix  # noqa: E402


runs, out = os.path.join(work, "runs"), os.path.join(work, "out")
committed = os.path.join(src, "validation", "small_matrix")
cases = ["s400e3_mu0.2", "s400e3_mu0.8_uncrushable"]
for name in cases + ["prep_s400e3"]:
    os.makedirs(os.path.join(runs, name))
    for f in os.listdir(os.path.join(committed, name)):
        a, b = os.path.join(committed, name, f), os.path.join(runs, name, f.removesuffix(".gz"))
        if f.endswith(".gz"):
            with gzip.open(a, "rb") as i, open(b, "wb") as o:
                shutil.copyfileobj(i, o)
        else:
            shutil.copyfile(a, b)
# As run_matrix.sh writes them: the prepared state by its absolute path on the running machine.
prepared = os.path.join(os.path.abspath(runs), "prep_s400e3", "prepared.bin")
for name in cases:
    path = os.path.join(runs, name, "summary.json")
    with open(path) as f:
        s = json.load(f)
    s["prepared_from"]["file"] = prepared
    with open(path, "w") as f:
        json.dump(s, f, indent=2)
# A case still running: copied only once it has completed.
os.makedirs(os.path.join(runs, "s400e3_mu0.4"))
shutil.copyfile(os.path.join(runs, cases[0], "history.csv"), os.path.join(runs, "s400e3_mu0.4", "history.csv"))
with open(os.path.join(runs, "s400e3_mu0.4", "summary.json"), "w") as f:
    json.dump({"status": "interrupted"}, f)

collect_matrix.main([runs, "--out", out])

if os.path.exists(os.path.join(out, "s400e3_mu0.4")):
    fail("an unfinished case was copied")
for name in cases:
    for f in ("history.csv", "breaks.csv"):
        with open(os.path.join(runs, name, f), "rb") as a, gzip.open(os.path.join(out, name, f + ".gz"), "rb") as b:
            if a.read() != b.read():
                fail(f"{name}/{f}.gz does not hold {f} byte for byte")
    for f in ("inputs.txt", "psd.csv"):
        with open(os.path.join(runs, name, f), "rb") as a, open(os.path.join(out, name, f), "rb") as b:
            if a.read() != b.read():
                fail(f"{name}/{f} differs from the run's")
    with open(os.path.join(out, name, "summary.json")) as f:
        text = f.read()
    if os.path.abspath(runs) in text:
        fail(f"{name}/summary.json still names {os.path.abspath(runs)}")
    if json.loads(text)["prepared_from"]["file"] != "prep_s400e3/prepared.bin":
        fail(f"{name}/summary.json: prepared_from.file is {json.loads(text)['prepared_from']['file']}")

with open(os.path.join(out, "README.md")) as f:
    rows = [line for line in f if line.startswith("| s400e3")]
if sorted(r.split("|")[1].strip() for r in rows) != sorted(cases):
    fail(f"table rows {[r.split('|')[1].strip() for r in rows]}, expected {cases}")
for name in cases:
    with open(os.path.join(runs, name, "history.csv"), newline="") as f:
        shear = [r for r in csv.DictReader(f) if r["stage"] == "shear"]
    e = np.array([float(r["axial_strain"]) for r in shear])
    q = np.array([float(r["q"]) for r in shear])
    mean = np.array([q[np.abs(e - x) <= 0.0025].mean() for x in e])  # Pa, over +-0.25% strain
    row = next(r for r in rows if r.split("|")[1].strip() == name)
    shown = float(row.split("|")[6].split(" at ")[0])  # kPa
    # 0.5 kPa: the table prints whole kPa
    if abs(shown - mean.max() / 1e3) > 0.5:
        fail(f"{name}: table peak q {shown} kPa, the shear rows give {mean.max() / 1e3:.1f} kPa")
# The preparation redone (another file hash, the same state: only its wall times differ): the
# copy keeps the replaced one's summary as summary.<hash>.json, and report.py traces the cases
# sheared from either to the state hash.
sys.path.insert(0, os.path.join(src, "validation"))
import report  # noqa: E402
path = os.path.join(runs, "prep_s400e3", "summary.json")
with open(path) as f:
    prep = json.load(f)
first, state = prep["prepared"]["hash"], prep["state_hash"]
os.utime(path, (os.path.getmtime(path) + 10,) * 2)  # newer than any copy in OUT
open(os.path.join(runs, "prep_s400e3", "prepared.bin"), "wb").close()  # finished: it saved its state
collect_matrix.copy_finished(runs, out)  # copies the preparation first as it was, ...
with open(path) as f:
    prep = json.load(f)
prep["prepared"]["hash"] = "0123456789abcdef"  # ... then as redone, in another wall time
first_seconds = report.stage_seconds(prep)
for st in prep["stages"]:
    st["seconds"] *= 3.0
with open(path, "w") as f:
    json.dump(prep, f, indent=2)
os.utime(path, (os.path.getmtime(path) + 20,) * 2)
collect_matrix.copy_finished(runs, out)
with open(os.path.join(out, "prep_s400e3", "summary.json")) as f:
    if json.load(f)["prepared"]["hash"] != "0123456789abcdef":
        fail("the redone preparation was not copied")
if not os.path.isfile(os.path.join(out, "prep_s400e3", f"summary.{first}.json")):
    fail(f"the replaced preparation's summary was not kept as summary.{first}.json")
states = report.prepared_states(out)
if states != {first: state, "0123456789abcdef": state}:
    fail(f"prepared states {states}")
# The cases were sheared from the first preparation: the table gives its wall time, not the
# redone one's.
for line in collect_matrix.table(out)[2:]:
    cells = [c.strip() for c in line.split("|")]
    if cells[5] != collect_matrix.hours(first_seconds):
        fail(f"{cells[1]}: preparation h {cells[5]}, the preparation it was sheared from took "
             f"{collect_matrix.hours(first_seconds)} h")
print(f"collect_matrix: {len(cases)} cases copied and tabulated, the unfinished one left; a redone "
      "preparation keeps the summary of the one it replaced")
