#!/usr/bin/python3
"""Keeps the small results of finished matrix cases in the repository, and tabulates them.

    /usr/bin/python3 validation/collect_matrix.py RUNS_DIR [--out validation/paper_matrix]

RUNS_DIR is a validation/run_matrix.sh output folder. Every completed case (and every finished
preparation) is copied to OUT/<case>/: summary.json, inputs.txt, psd.csv, history.csv and
breaks.csv (the last two gzip-compressed, as figures.py and report.py read them). OUT/README.md
then gets one table row per case, computed from those files (report.py's measures: peaks and
end values of q and q/p from the running mean over +-0.25% axial strain). Cases already in OUT
are copied again only if RUNS_DIR holds a newer summary.json. Needs python3-numpy.
"""
import argparse
import gzip
import json
import os
import shutil
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import report  # noqa: E402  (the claims' measures, so the table and the report agree)

STRAINS_V = (0.01, 0.02, 0.05, 0.10, 0.20)  # eps_v columns
STRAINS_B = (0.05, 0.10, 0.20)               # B_b, B_r columns
REACHED = 5e-4  # the last row reports the step before the stage stopped at its target strain


def finished(folder):
    try:
        with open(os.path.join(folder, "summary.json")) as f:
            status = json.load(f).get("status")
    except (OSError, ValueError):
        return False
    return status == "completed" or (status == "prepared" and os.path.isfile(os.path.join(folder, "prepared.bin")))


def prepared_hash(summary_path):
    """The file hash of the prepared state a preparation's summary.json names, or None."""
    try:
        with open(summary_path) as f:
            return (json.load(f).get("prepared") or {}).get("hash")
    except (OSError, ValueError):
        return None


def copy_case(src, dst):
    os.makedirs(dst, exist_ok=True)
    # A preparation redone (its file hash changes with the wall times it records, even for the
    # same state) keeps the summary of the one it replaces as summary.<hash>.json, so the cases
    # sheared from either can still be traced to their state (report.py, prepared_states).
    old, new = prepared_hash(os.path.join(dst, "summary.json")), prepared_hash(os.path.join(src, "summary.json"))
    if old and new and old != new:
        shutil.copyfile(os.path.join(dst, "summary.json"), os.path.join(dst, f"summary.{old}.json"))
    for name in ("inputs.txt", "psd.csv"):
        if os.path.isfile(os.path.join(src, name)):
            shutil.copyfile(os.path.join(src, name), os.path.join(dst, name))
    # summary.json names the prepared state a case started from by the path it was run with;
    # in the repository that path is given relative to the runs folder (prep_.../prepared.bin),
    # which the copied folders mirror, not as the absolute path of the machine that ran it.
    with open(os.path.join(src, "summary.json")) as f:
        text = f.read()
    runs = os.path.dirname(os.path.abspath(src)) + os.sep
    with open(os.path.join(dst, "summary.json"), "w") as f:
        f.write(text.replace(json.dumps(runs)[1:-1], ""))
    for name in ("history.csv", "breaks.csv"):
        path = os.path.join(src, name)
        if os.path.isfile(path):
            with open(path, "rb") as i, gzip.GzipFile(os.path.join(dst, name + ".gz"), "wb", mtime=0) as o:
                shutil.copyfileobj(i, o)


def copy_finished(runs_dir, out, links=True):
    """Copies every finished case of runs_dir to out/<case>/ (copy_case), unless out holds it
    from a summary.json at least as new. links=False leaves out folders that are symbolic links
    (a preparation another runs folder made and this one shears from, run_matrix.sh
    --preparations: it is kept where it was made)."""
    os.makedirs(out, exist_ok=True)
    for name in sorted(os.listdir(runs_dir)):
        src, dst = os.path.join(runs_dir, name), os.path.join(out, name)
        if not (os.path.isdir(src) and finished(src)) or (not links and os.path.islink(src)):
            continue
        old = os.path.join(dst, "summary.json")
        if os.path.isfile(old) and os.path.getmtime(old) >= os.path.getmtime(os.path.join(src, "summary.json")):
            continue
        copy_case(src, dst)
        print(f"copied {name}")


def hours(seconds):
    return f"{seconds / 3600:.2f}"


def cell(run, col, strain):
    """The column at an axial strain, or '-' past the run's end."""
    if strain > report.end(run, "axial_strain") + REACHED:
        return "-"
    return report.pct(report.at_strain(run, col, strain))


def row(run, prep_seconds):
    s = run.summary
    shear = run.stage("shear")
    q = report.smooth(run, "q")
    k = int(np.argmax(q))
    ev = run.c["volumetric_strain"]
    dil = report.pct(float(run.c["axial_strain"][int(np.argmax(ev))]))
    ratio = report.end(run, "E_friction") / report.end(run, "E_boundary")
    return ("| " + " | ".join([
        run.name, s.get("crumble_commit", "-"), f"{shear['steps']}", hours(shear["seconds"]),
        hours(prep_seconds) if prep_seconds else "-",
        f"{q[k] / 1e3:.0f} at {report.pct(float(run.c['axial_strain'][k]))}",
        f"{float(np.max(report.smooth(run, 'stress_ratio'))):.3f}",
        " / ".join(cell(run, "volumetric_strain", e) for e in STRAINS_V), dil,
        " / ".join(cell(run, "bond_broken_ratio", e) for e in STRAINS_B),
        " / ".join(cell(run, "breakage_index", e) for e in STRAINS_B),
        f"{ratio:.3f}"]) + " |")


def table(out):
    runs = report.find_runs(out, {})
    lines = ["| case | commit | shear steps | shear h | preparation h | peak q (kPa) at eps_a | peak q/p | "
             "eps_v at " + " / ".join(report.pct(e) for e in STRAINS_V) + " | dilation starts at eps_a | "
             "B_b at " + " / ".join(report.pct(e) for e in STRAINS_B) + " | "
             "B_r (Eq. 2) at " + " / ".join(report.pct(e) for e in STRAINS_B) + " | E_f / E_w at the end |",
             "|" + "---|" * 12]
    for run in sorted((r for r in runs if r.completed), key=lambda r: (r.stress, not r.crushable, r.mu)):
        lines.append(row(run, preparation_seconds(out, run)))
    return lines


def preparation_seconds(out, run):
    """Wall seconds of the preparation a case was sheared from: the summary of its stress's
    preparation folder whose file hash is the one the case's summary names (summary.json, or
    summary.<hash>.json for a preparation since redone; copy_case), None if neither is it."""
    folder = os.path.join(out, f"prep_s{run.name.split('_')[0][1:]}")
    wanted = (run.summary.get("prepared_from") or {}).get("hash")
    for name in ("summary.json", f"summary.{wanted}.json"):
        path = os.path.join(folder, name)
        if os.path.isfile(path) and (wanted is None or prepared_hash(path) == wanted):
            with open(path) as f:
                return report.stage_seconds(json.load(f))
    return None


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("runs_dir")
    p.add_argument("--out", default=os.path.join(report.REPO, "validation", "paper_matrix"))
    a = p.parse_args(argv)
    if not os.path.isdir(a.runs_dir):
        p.error(f"{a.runs_dir} is not a folder")
    copy_finished(a.runs_dir, a.out)
    lines = table(a.out)
    readme = os.path.join(a.out, "README.md")
    head = []
    if os.path.isfile(readme):  # the text above the table is kept as written
        with open(readme) as f:
            text = f.read()
        head = [text.split("<!-- table -->")[0].rstrip(), ""] if "<!-- table -->" in text else []
    with open(readme, "w") as f:
        f.write("\n".join(head + ["<!-- table -->", *lines]) + "\n")
    print(readme)
    return 0


if __name__ == "__main__":
    sys.exit(main())
