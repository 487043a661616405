"""Run folders made from a committed case (history.csv.gz, breaks.csv.gz, psd.csv, summary.json)
for the validation scripts' tests: the case as run, its shear rows' q scaled, its preparation's
broken bonds set."""
import csv
import gzip
import io
import json
import os
import shutil


def copy_case(case, folder, q_factor=1.0, broken=None, broken_first=0, extra=("inputs.txt",), shear=None):
    """FOLDER: the case, its shear rows' q times q_factor; with broken given, the isotropic stage
    lost that many bonds (summary.json), broken_first of them by its first history row; shear
    maps a column to a function of the axial strain that replaces it in the shear rows."""
    os.makedirs(folder)
    for name in ("psd.csv",) + tuple(extra):
        if os.path.isfile(os.path.join(case, name)):
            shutil.copyfile(os.path.join(case, name), os.path.join(folder, name))
    with open(os.path.join(case, "summary.json")) as f:
        summary = json.load(f)
    if broken is not None:
        summary["stages"][0]["bonds_broken"] = broken
    with open(os.path.join(folder, "summary.json"), "w") as f:
        json.dump(summary, f)
    with gzip.open(os.path.join(case, "breaks.csv.gz"), "rb") as i, open(os.path.join(folder, "breaks.csv"), "wb") as o:
        shutil.copyfileobj(i, o)
    with gzip.open(os.path.join(case, "history.csv.gz"), "rt", newline="") as f:
        rows = list(csv.reader(f))
    q, stage, intact = rows[0].index("q"), rows[0].index("stage"), rows[0].index("bonds_intact")
    first = next(r for r in rows[1:] if r[stage] == "isotropic")
    first[intact] = str(int(first[intact]) - broken_first)
    eps = rows[0].index("axial_strain")
    for r in rows[1:]:
        if r[stage] == "shear":
            r[q] = repr(float(r[q]) * q_factor)
            for col, f in (shear or {}).items():
                r[rows[0].index(col)] = repr(float(f(float(r[eps]))))
    text = io.StringIO()
    csv.writer(text, lineterminator="\n").writerows(rows)
    with open(os.path.join(folder, "history.csv"), "w") as f:
        f.write(text.getvalue())
    return folder
