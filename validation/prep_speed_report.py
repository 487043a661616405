#!/usr/bin/python3
"""Does a shorter preparation change the sheared response? The paper's case (400 kPa, mu 0.4) at
one specimen size, prepared the default way (validation/size_study.sh, folders n<N>_seed<S>) and
another way (size_study.sh --set ... --tag TAG, folders n<N>_seed<S>_<TAG>), several seeds each.

    /usr/bin/python3 validation/prep_speed_report.py SIZE_RUNS_DIR --size N --tag TAG
        [--full [LABEL=]PREP_DIR ...] [--out validation/prep_speed]

Completed runs are copied to OUT/<run>/; OUT/README.md gets the criterion, the preparations'
cost (steps of the isotropic stage), the comparison and OUT/prep_curves.png. --full names
preparations of the full specimen (crumble run --prepare folders, each optionally with a label,
for example the settings that made it), whose steps, volumetric strain and broken bonds are
listed beside.

The criterion, fixed before any shorter preparation was sheared: the other preparation keeps the
sheared response when, for each of q (its running mean over +-0.25% axial strain), eps_v and B_b,
the mean over its seeds differs from the mean over the default's seeds by at most the default
seeds' range (largest less smallest) at that strain, or by 1% of the largest magnitude of the
default's mean curve where that range is smaller (before any break every seed has B_b = 0), at
every 1% of axial strain from 1% to 20% (or to the shortest run's end); and its mean peak q differs
from the default's by at most the default seeds' range of peak q.
"""
import argparse
import json
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import collect_matrix  # noqa: E402
import report  # noqa: E402
import size_report  # noqa: E402

FLOOR = 0.01  # of the default mean curve's largest magnitude: where all seeds agree to the bit


def runs_of(folder, size, tag):
    """The completed runs of one preparation: n<size>_seed<S>, with _<tag> when tag is given."""
    pattern = re.compile(rf"^n{size}_seed\d+" + (rf"_{re.escape(tag)}$" if tag else "$"))
    out = []
    for name in sorted(os.listdir(folder)):
        if pattern.match(name):
            run = report.Run(os.path.join(folder, name), 0.4, 400e3, True, {})
            if run.completed:
                out.append(run)
    return out


def compare(default, other):
    """({col: worst |mean difference| / allowance}, (peak difference, peak allowance)); a worst
    value at most 1 passes."""
    reach = min(report.end(r, "axial_strain") for r in default + other) + 5e-4
    grid = size_report.GRID[size_report.GRID <= reach]
    worst = {}
    for col, _, _ in size_report.COLUMNS:
        a = np.array([size_report.on_grid(r, col, grid) for r in default])
        b = np.mean([size_report.on_grid(r, col, grid) for r in other], axis=0)
        allowance = np.maximum(a.max(axis=0) - a.min(axis=0), FLOOR * float(np.max(np.abs(a.mean(axis=0)))))
        worst[col] = float(np.max(np.abs(b - a.mean(axis=0)) / allowance))
    peaks_a = [float(np.max(report.smooth(r, "q"))) for r in default]
    peaks_b = [float(np.max(report.smooth(r, "q"))) for r in other]
    return worst, (abs(np.mean(peaks_b) - np.mean(peaks_a)), max(peaks_a) - min(peaks_a))


def iso_steps(run):
    return (run.stage("isotropic") or {}).get("steps")


def preparation_row(label, runs):
    steps = [iso_steps(r) for r in runs]
    peaks = [float(np.max(report.smooth(r, "q"))) / 1e3 for r in runs]
    return (f"| {label} | {len(runs)} | {np.mean(steps):,.0f} ({min(steps):,}-{max(steps):,}) | "
            + " | ".join(size_report.prep_cells(runs)) + f" | {np.mean(peaks):.0f} ({min(peaks):.0f}-{max(peaks):.0f}) |")


def full_row(arg):
    """A row for --full's LABEL=DIR (or DIR, labelled by its folder name)."""
    label, _, folder = arg.rpartition("=")
    label = label or os.path.basename(os.path.normpath(folder))
    with open(os.path.join(folder, "summary.json")) as f:
        summary = json.load(f)
    stage = next((s for s in summary.get("stages", []) if s["name"] == "isotropic"), {})
    final, total = stage.get("final", {}), stage.get("bonds_intact_at_start") or 0
    broken = f"{100.0 * stage.get('bonds_broken', 0) / total:.2f}%" if total else "-"
    return (f"| {label} | {summary.get('status')} | {stage.get('steps', 0):,} | "
            f"{final.get('volumetric_strain', float('nan')):.4f} | {final.get('p', float('nan')) / 1e3:.1f} | {broken} |")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("size_runs")
    p.add_argument("--size", type=int, required=True)
    p.add_argument("--tag", required=True)
    p.add_argument("--full", nargs="*", default=[])
    p.add_argument("--out", default=os.path.join(report.REPO, "validation", "prep_speed"))
    a = p.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    wanted = re.compile(rf"^n{a.size}_seed\d+(_{re.escape(a.tag)})?$")
    for name in sorted(os.listdir(a.size_runs)):
        src = os.path.join(a.size_runs, name)
        if wanted.match(name) and os.path.isdir(src) and collect_matrix.finished(src):
            collect_matrix.copy_case(src, os.path.join(a.out, name))
    default, other = runs_of(a.out, a.size, None), runs_of(a.out, a.size, a.tag)
    lines = ["# Does a shorter preparation change the sheared response?", "",
             __doc__.split("\n\n", 3)[3].strip().replace("\n", " "), "",
             f"Made by `validation/prep_speed_report.py` from the runs of `validation/size_study.sh` at "
             f"{a.size} agglomerates, the default preparation against `{a.tag}`.", ""]
    judged = len(default) >= 2 and bool(other)
    if judged:
        lines += judgement(a, default, other)
    else:  # the preparations' cost can be listed before the sheared runs exist
        lines += [f"Not yet judged: the comparison needs at least two completed n{a.size}_seed<S> runs and one "
                  f"n{a.size}_seed<S>_{a.tag}; there are {len(default)} and {len(other)}.", ""]
    if a.full:
        lines += ["The full specimen's preparations:", "",
                  "| preparation | status | isotropic steps | volumetric strain | p at the end (kPa) | bonds broken |",
                  "|---|---|---|---|---|---|"] + [full_row(f) for f in a.full] + [""]
    if judged:
        lines += ["![prep curves](prep_curves.png)", ""]
    with open(os.path.join(a.out, "README.md"), "w") as f:
        f.write("\n".join(lines))
    print(os.path.join(a.out, "README.md"))
    return 0


def judgement(a, default, other):
    """The comparison's table, worst differences and verdict; draws OUT/prep_curves.png."""
    worst, (peak_diff, peak_range) = compare(default, other)
    size_report.plot_bands([("default preparation", default), (a.tag, other)],
                           min(report.end(r, "axial_strain") for r in default + other),
                           "two preparations of one specimen size", os.path.join(a.out, "prep_curves.png"))
    keeps = all(v <= 1.0 for v in worst.values()) and peak_diff <= peak_range
    return ["| preparation | seeds | isotropic steps, mean (range) | bonds broken in preparation | "
            "of them by the first history row | peak q (kPa), mean (range) |", "|---|---|---|---|---|---|",
            preparation_row("default", default), preparation_row(a.tag, other), "",
            "Worst difference of the means over the allowance (at most 1 passes): " + ", ".join(
                f"{label.split(' (')[0]} {worst[col]:.2f}" for col, label, _ in size_report.COLUMNS)
            + f"; peak q {peak_diff / 1e3:.0f} kPa apart against a seed range of {peak_range / 1e3:.0f} kPa.", "",
            f"Verdict: `{a.tag}` {'keeps' if keeps else 'does not keep'} the sheared response within the spread "
            "between seeds.", ""]


if __name__ == "__main__":
    sys.exit(main())
