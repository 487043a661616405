#!/usr/bin/python3
"""How large must a specimen be? Compares the paper's case (400 kPa, mu 0.4) on smaller cubes
(validation/size_study.sh) with the full 562-agglomerate specimen.

    /usr/bin/python3 validation/size_report.py SIZE_RUNS_DIR FULL_CASE_DIR [--golden CASE_DIR]
        [--out validation/size_study]

SIZE_RUNS_DIR holds n<N>_seed<S> folders (validation/size_study.sh); FULL_CASE_DIR is the full
specimen's case (a validation/run_matrix.sh case folder, or its copy under validation/paper_matrix).
Completed runs are copied to OUT/<run>/ (summary.json, psd.csv, history.csv.gz, breaks.csv.gz);
OUT/README.md gets the criterion, a table and OUT/size_curves.png (q, eps_v and B_b against axial
strain, each size's seeds as a band around their mean). The table also gives what each size
brings to shearing: the share of its bonds broken in the preparation, and of them in its first
history row (the first 1,000 steps: the overlaps of the generated agglomerates pushing apart),
and what the golden friction sweep (tests/golden: one preparation, four frictions sheared to 10%,
two at a time on two cores) would take at that size, from its step counts.
--golden adds a row for the case of another scene judged the same way, the golden runs' scene
(validation/small_matrix/s400e3_mu0.4: scenes/small_triaxial.toml, sheared to 10%).

The criterion, fixed before any size was compared: a size "stays within 10%" of the full
specimen when, for each of q (its running mean over +-0.25% axial strain), eps_v and B_b, the
mean over its seeds differs from the full specimen's curve by at most 10% of that curve's largest
magnitude, at every 1% of axial strain from 1% to 20% (or to the shorter run's end). The answer
is the smallest size that does.
"""
import argparse
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import collect_matrix  # noqa: E402
import report  # noqa: E402

NAME_RE = re.compile(r"^n(?P<n>\d+)_seed(?P<seed>\d+)$")
TOLERANCE = 0.10
GRID = np.arange(0.01, 0.20 + 1e-9, 0.01)
FULL = 562
# The sheared paper specimen on one quiet core, AVX kernels (validation/bench/README.md, medians
# of nine rounds): the rate the golden-sweep estimate assumes; the cost per ball is about the
# same from 1,000 to 100,000 balls.
NS_PER_BALL_STEP = 301.0
COLUMNS = (("q", "q (kPa)", 1e-3), ("volumetric_strain", "eps_v (%)", 100.0), ("bond_broken_ratio", "B_b (%)", 100.0))


def curve(run, col):
    y = report.smooth(run, col) if col == "q" else run.c[col]
    return run.c["axial_strain"], y


def on_grid(run, col, grid):
    x, y = curve(run, col)
    return np.interp(grid, x, y)


def judge(size_runs, full):
    """{N: (seed count, {col: worst deviation / scale}, peak q mean, peak q spread)}"""
    top = report.end(full, "axial_strain") + 5e-4
    out = {}
    for n, runs in sorted(size_runs.items()):
        reach = min(top, min(report.end(r, "axial_strain") for r in runs) + 5e-4)
        grid = GRID[GRID <= reach]
        worst = {}
        for col, _, _ in COLUMNS:
            ref = on_grid(full, col, grid)
            scale = float(np.max(np.abs(curve(full, col)[1])))
            mean = np.mean([on_grid(r, col, grid) for r in runs], axis=0)
            worst[col] = float(np.max(np.abs(mean - ref)) / scale) if scale > 0 else float("nan")
        peaks = [float(np.max(report.smooth(r, "q"))) for r in runs]
        out[n] = (len(runs), worst, float(np.mean(peaks)), float(np.max(peaks) - np.min(peaks)))
    return out


def within(worst):
    return all(v <= TOLERANCE for v in worst.values())


def prep_breaks(run):
    """(% of the bonds broken in the isotropic stage, % broken by its first history row)."""
    stage = run.stage("isotropic") or {}
    total = stage.get("bonds_intact_at_start")
    iso = [k for k, st in enumerate(run.stages) if st == "isotropic"]
    if not total or not iso:
        return float("nan"), float("nan")
    first = total - run.all["bonds_intact"][iso[0]]
    return 100.0 * stage["bonds_broken"] / total, 100.0 * first / total


def golden_minutes(run, strain=0.10):
    """Minutes the golden sweep would take at this run's size: its preparation once, then four
    shears to `strain` two at a time on two cores, balls x (prep steps + 2 shear steps to
    `strain`) x NS_PER_BALL_STEP. Steps, not wall times: the runs' wall times depend on what else
    the machine ran. NaN when the run does not reach `strain`."""
    prep = run.stage("isotropic") or {}
    e, step = run.c["axial_strain"], run.c["step"]
    balls = (run.summary or {}).get("balls")
    # A stage ends within one step's strain (about 1e-7) of its target.
    if not balls or not prep.get("steps") or e.size == 0 or e.max() < strain - 1e-6:
        return float("nan")
    # Shearing starts where the preparation ends: history steps count from the run's first step.
    to_strain = float(step[np.argmax(e >= strain - 1e-6)] - prep["steps"])
    return balls * (prep["steps"] + 2.0 * to_strain) * NS_PER_BALL_STEP * 1e-9 / 60.0


def prep_cells(runs):
    """The two prep_breaks shares as table cells: the seeds' mean, and their range with several."""
    cells = []
    for values in zip(*(prep_breaks(r) for r in runs)):
        lo, hi = min(values), max(values)
        cells.append(f"{np.mean(values):.2f}%" + (f" ({lo:.2f}-{hi:.2f}%)" if len(values) > 1 else ""))
    return cells


def plot_bands(groups, top, title, path, full=None):
    """q, eps_v and B_b against axial strain to top: each group's (label, runs) seed mean with
    the range over its seeds as a band, and the full specimen's curve in black if given."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    grid = np.linspace(0.0, top, 400)
    for ax, (col, label, unit) in zip(axes, COLUMNS):
        for name, runs in groups:
            ys = np.array([on_grid(r, col, grid) for r in runs]) * unit
            line, = ax.plot(100 * grid, ys.mean(axis=0), label=f"{name} ({len(runs)} seed{'s' * (len(runs) > 1)})")
            if len(runs) > 1:
                ax.fill_between(100 * grid, ys.min(axis=0), ys.max(axis=0), color=line.get_color(), alpha=0.2)
        if full is not None:
            ax.plot(100 * grid, on_grid(full, col, grid) * unit, "k", lw=2, label=f"{FULL} (full)")
        ax.set_xlabel("axial strain (%)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"400 kPa, mu 0.4: {title} (bands: range over seeds)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("size_runs")
    p.add_argument("full_case")
    p.add_argument("--golden")
    p.add_argument("--out", default=os.path.join(report.REPO, "validation", "size_study"))
    a = p.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    for name in sorted(os.listdir(a.size_runs)):
        src = os.path.join(a.size_runs, name)
        if NAME_RE.match(name) and os.path.isdir(src) and collect_matrix.finished(src):
            collect_matrix.copy_case(src, os.path.join(a.out, name))
    size_runs = {}
    for name in sorted(os.listdir(a.out)):
        m = NAME_RE.match(name)
        if m:
            run = report.Run(os.path.join(a.out, name), 0.4, 400e3, True, {})
            if run.completed:
                size_runs.setdefault(int(m["n"]), []).append(run)
    full = report.Run(os.path.abspath(a.full_case), 0.4, 400e3, True, {})
    if not full.completed:
        p.error(f"{a.full_case} is not a completed case")
    if not size_runs:
        p.error(f"no completed n<N>_seed<S> run in {a.size_runs} or {a.out}")
    verdicts = judge(size_runs, full)
    plot_bands([(f"{n} agglomerates", runs) for n, runs in sorted(size_runs.items())], report.end(full, "axial_strain"),
               "specimen size against the full specimen", os.path.join(a.out, "size_curves.png"), full)
    full_peak = float(np.max(report.smooth(full, "q")))
    lines = ["# How large must a specimen be?", "",
             __doc__.split("\n\n", 2)[2].strip().replace("\n", " "), "",
             f"Made by `validation/size_report.py` from the runs of `validation/size_study.sh` and the full "
             f"specimen's case `{os.path.basename(os.path.normpath(a.full_case))}` (peak q {full_peak / 1e3:.0f} kPa).", "",
             "| agglomerates | seeds | peak q (kPa), seed mean | peak q spread over seeds (kPa) | worst q deviation | "
             "worst eps_v deviation | worst B_b deviation | within 10% | bonds broken in preparation | "
             "of them by the first history row | golden sweep at this size (min) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    def cost(runs):
        minutes = [golden_minutes(r) for r in runs]
        return "-" if all(np.isnan(minutes)) else f"{np.nanmean(minutes):.0f}"

    def row(label, runs, verdict):
        count, worst, peak, spread = verdict  # spread None: not a size of the study
        return (f"| {label} | {count} | {peak / 1e3:.0f} | {'-' if spread is None else f'{spread / 1e3:.0f}'} | "
                + " | ".join(f"{100 * worst[c]:.1f}%" for c, _, _ in COLUMNS)
                + f" | {'yes' if within(worst) else 'no'} | " + " | ".join(prep_cells(runs)) + f" | {cost(runs)} |")

    smallest = next((n for n, v in verdicts.items() if within(v[1])), None)
    lines += [row(n, size_runs[n], v) for n, v in verdicts.items()]
    if a.golden:
        golden = report.Run(os.path.abspath(a.golden), 0.4, 400e3, True, {})
        if not golden.completed:
            p.error(f"{a.golden} is not a completed case")
        reach = min(report.end(golden, "axial_strain"), report.end(full, "axial_strain"))
        lines.append(row(f"golden: {report.agglomerates(golden.scene)} in `{golden.scene}`, to {100 * reach:.0f}%",
                         [golden], judge({0: [golden]}, full)[0][:3] + (None,)))
    lines.append(f"| {FULL} (full) | 1 | {full_peak / 1e3:.0f} | - | - | - | - | - | " + " | ".join(prep_cells([full]))
                 + f" | {cost([full])} |")
    lines += ["", f"Smallest size within 10%: {smallest if smallest else 'none of those run'}.", "",
              "A smaller cube at the same void ratio starts further from the full specimen than its "
              "shearing shows: its exo-spheres cannot use the layer next to the rigid walls, so the "
              "generated agglomerates overlap more and push apart at the first steps, breaking bonds "
              "before any load (the bonds-broken columns). `crumble check scenes/paper_triaxial.toml --set "
              "specimen.agglomerates=N --set 'specimen.box=[E, E, E]'` (E as size_study.sh gives it) "
              "prints the exo-spheres' mean and largest overlap for each size.", "",
              f"The last column is what the golden friction sweep (tests/golden: one preparation, four "
              f"frictions sheared to 10%, two at a time) would take at that size on two quiet cores: "
              f"balls x (preparation steps + 2 x shear steps to 10%) x {NS_PER_BALL_STEP:.0f} ns (the "
              f"sheared paper specimen's cost per ball-step, validation/bench/README.md), the seeds' "
              f"mean. On the golden row it is the sweep ctest runs, which takes about 8-10 minutes on "
              f"a shared machine; CI runs every test within 90 minutes on two cores.", "",
              "![size curves](size_curves.png)", ""]
    with open(os.path.join(a.out, "README.md"), "w") as f:
        f.write("\n".join(lines))
    print(os.path.join(a.out, "README.md"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
