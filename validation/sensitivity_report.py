#!/usr/bin/python3
"""What the paper leaves unstated, reading by reading: each case of validation/sensitivity.sh
against the matrix case of the same friction, stress and crushability.

    /usr/bin/python3 validation/sensitivity_report.py SENS_DIR MATRIX_DIR [--out validation/sensitivity]

SENS_DIR holds one run_matrix.sh folder per reading (SENS_DIR/<reading>/<case>); MATRIX_DIR the
matrix's cases (a run_matrix.sh folder or validation/paper_matrix). Completed cases are copied to
OUT/<reading>/<case>/ as collect_matrix.py copies them; OUT/README.md gets one row per reading
and case: the quantities below for the matrix case and for the reading, and the change.

The readings shear to 10% axial strain, so both sides are taken over 0-10%: the peak of q (its
running mean over +-0.25% axial strain) and the strain at it, eps_v at 5% and 10%, B_b at 5% and
10% and E_f / E_w at 10%, the running-mean q at 10% over its peak, and the axial strain where
dilation starts (where eps_v is largest); and the void ratio after preparation (the box over
the balls' volume, less one; from a final.csv of the runs, so '-' where none is at hand). A change is the reading's value less the matrix's,
relative to the matrix's value for q, q_10 / q_peak, B_b and E_f / E_w, in percentage points
of strain for the strains.

Each reading and the matrix itself are judged on the paper's claims 3 and 4 as
validation/report.py judges them, taken to 10% (criteria fixed before any reading's result was
looked at):
claim 3, a case softens when its running-mean q at 10% is below 90% of its peak, and the paper
has hardening at mu 0.2 and 0.4, softening at 0.6 and 0.8; claim 4, eps_v peaks above zero at an
axial strain within 1-3% and falls after it. A reading reproduces a claim when every one of its
cases does.

The defaults of scenes/paper_triaxial.toml follow from the readings by a rule written after the
first reading's result (intra_0.5) and before any other's: the default stays the paper's text
read literally (0.05 m/s per platen, one friction mu for every contact in shearing, local
damping 0.7, the preparation at friction 0.01) unless a reading, sheared at both frictions of
sensitivity.sh (0.4 and 0.8), reproduces claims 3 and 4 where the matrix does not and keeps the
friction trends the matrix shows at those two frictions (peak q and B_b at 10% rising with mu,
eps_v at 10% falling); such a reading replaces the default it varies. A reading that reproduces
one of the two claims is reported, and changes nothing.
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import collect_matrix  # noqa: E402
import report  # noqa: E402

TO = 0.10  # axial strain the readings shear to
FRICTIONS = (0.4, 0.8)  # the frictions sensitivity.sh shears each reading at


# (label, kind): kind "rel" changes are relative to the matrix's value, "pp" in percentage points.
MEASURES = [("peak q (kPa)", "rel"), ("at eps_a (%)", "pp"), ("eps_v at 5% (%)", "pp"),
            ("eps_v at 10% (%)", "pp"), ("B_b at 5% (%)", "rel"), ("B_b at 10% (%)", "rel"),
            ("E_f / E_w at 10%", "rel"), ("q_10 / q_peak", "rel"), ("dilation from eps_a (%)", "pp")]


def to_10(run):
    """Axial strain, running-mean q and eps_v of the rows up to 10% axial strain."""
    e = run.c["axial_strain"]
    inside = e <= TO + 1e-9
    return e[inside], report.smooth(run, "q")[inside], run.c["volumetric_strain"][inside]


def measures(run):
    """The values of MEASURES for one case, over 0-10% axial strain."""
    e, q, ev = to_10(run)
    k = int(np.argmax(q))
    return [q[k] / 1e3, 100.0 * float(e[k]),
            100.0 * report.at_strain(run, "volumetric_strain", 0.05),
            100.0 * report.at_strain(run, "volumetric_strain", TO),
            100.0 * report.at_strain(run, "bond_broken_ratio", 0.05),
            100.0 * report.at_strain(run, "bond_broken_ratio", TO),
            report.at_strain(run, "E_friction", TO) / report.at_strain(run, "E_boundary", TO),
            float(q[-1] / q[k]), 100.0 * float(e[int(np.argmax(ev))])]


def claims_3_4(run):
    """(softens, claim 3 as the paper, claim 4 as the paper) of one case, to 10%."""
    e, q, ev = to_10(run)
    softens = bool(q[-1] < report.SOFTENING * np.max(q))
    i = int(np.argmax(ev))
    contraction_then_dilation = bool(ev[i] > 0 and 0.01 <= e[i] <= 0.03 and ev[-1] < ev[i])
    return softens, softens == (run.mu >= 0.6), contraction_then_dilation


def verdicts(cases):
    """One line on claims 3 and 4 for a reading's (or the matrix's) cases."""
    judged = [(r, *claims_3_4(r)) for r in sorted(cases, key=lambda r: r.mu)]
    c3 = all(j[2] for j in judged)
    c4 = all(j[3] for j in judged)
    detail = "; ".join(f"mu {r.mu:g} {'softens' if soft else 'hardens'}" for r, soft, _, _ in judged)
    return (f"claim 3 {'reproduced' if c3 else 'not reproduced'} ({detail}); "
            f"claim 4 {'reproduced' if c4 else 'not reproduced'}")


def reproduces_3_4(cases):
    return all(c3 and c4 for _, c3, c4 in (claims_3_4(r) for r in cases))


def keeps_trends(cases):
    """Peak q and B_b at 10% rise with mu, eps_v at 10% falls (more dilation), over the cases."""
    by_mu = [measures(r) for r in sorted(cases, key=lambda r: r.mu)]
    return (report.rises([m[0] for m in by_mu]) and report.rises([m[5] for m in by_mu])
            and report.falls([m[3] for m in by_mu]))


def defaults(groups, bases):
    """The rule's outcome (the docstring's last paragraph): one line per reading, then the verdict."""
    full = lambda cases: sorted(round(r.mu, 6) for r in cases) == list(FRICTIONS)
    if not full(bases.values()):
        return ["- the matrix has not finished both frictions: no reading can decide yet"]
    if reproduces_3_4(bases.values()):
        return ["- the matrix itself reproduces claims 3 and 4: the defaults stay"]
    lines, chosen = [], []
    for reading, cases in groups.items():
        if not full(cases):
            lines.append(f"- {reading}: not sheared at both frictions yet, undecided")
            continue
        c34, trends = reproduces_3_4(cases), keeps_trends(cases)
        lines.append(f"- {reading}: claims 3 and 4 {'reproduced' if c34 else 'not both reproduced'}, friction "
                     f"trends {'kept' if trends else 'not kept'}: {'replaces' if c34 and trends else 'leaves'} the default")
        if c34 and trends:
            chosen.append(reading)
    lines.append("- the defaults: " + (f"replaced by {', '.join(chosen)}" if chosen else
                                       "the paper's text read literally, as they are"))
    return lines


def solid_volume(folders):
    """m^3: the balls' volume (overlaps counted twice, as DEM void ratios are) from the first
    final.csv in folders or their subfolders; None without one. Every case of one scene and
    seed has the same balls, so one file serves them all."""
    for folder in folders:
        for sub in [folder] + sorted(os.path.join(folder, f) for f in os.listdir(folder)):
            path = os.path.join(sub, "final.csv")
            if os.path.isfile(path):
                _, rows = report.read_csv(path)
                return float(sum(4.0 / 3.0 * np.pi * float(r[4]) ** 3 for r in rows))
    return None


def void_ratio(run, v_solid):
    """The void ratio after preparation, V_box / V_balls - 1, the box the scene's [specimen] box
    shortened by the isotropic stage's volumetric strain; None where it cannot be had."""
    box = ((run.spec or {}).get("specimen") or {}).get("box")
    iso = [k for k, st in enumerate(run.stages) if st == "isotropic"]
    if not (v_solid and box and iso):
        return None
    return float(np.prod(box) * (1.0 - run.all["volumetric_strain"][iso[-1]]) / v_solid - 1.0)


def change(reading, matrix, kind):
    if kind == "pp":
        return f"{reading - matrix:+.3g} pp"
    if matrix == 0.0:
        return "-" if reading == 0.0 else "new"
    return f"{100.0 * (reading - matrix) / abs(matrix):+.1f}%"


def table(sens_out, matrix_dir, v_solid=None):
    """The README's rows, and the reading cases whose matrix case has not finished."""
    matrix = {r.name: r for r in report.find_runs(matrix_dir, {}) if r.completed}
    lines = ["| reading | case | " + " | ".join(m[0] for m in MEASURES) + " | void ratio after preparation |",
             "|" + "---|" * (3 + len(MEASURES))]
    missing, judged, bases, groups = [], [], {}, {}
    for reading in sorted(os.listdir(sens_out)):
        folder = os.path.join(sens_out, reading)
        if not os.path.isdir(folder):
            continue
        compared = []
        for run in sorted((r for r in report.find_runs(folder, {}) if r.completed), key=lambda r: r.name):
            base = matrix.get(run.name)
            if base is None:
                missing.append(f"{reading}/{run.name}")
                continue
            cells = [f"{b:.4g} -> {v:.4g} ({change(v, b, kind)})"
                     for v, b, (_, kind) in zip(measures(run), measures(base), MEASURES)]
            e = [void_ratio(r, v_solid) for r in (base, run)]
            cells.append(f"{e[0]:.4g} -> {e[1]:.4g}" if None not in e else "-")
            lines.append(f"| {reading} | {run.name} | " + " | ".join(cells) + " |")
            compared.append(run)
            bases[base.name] = base
        if compared:
            groups[reading] = compared
            judged.append(f"- {reading} ({', '.join(r.name for r in compared)}): {verdicts(compared)}")
    if bases:
        judged.insert(0, f"- the matrix ({', '.join(sorted(bases))}): {verdicts(bases.values())}")
    return lines, missing, judged, groups, bases


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("sens_dir")
    p.add_argument("matrix_dir")
    p.add_argument("--out", default=os.path.join(report.REPO, "validation", "sensitivity"))
    a = p.parse_args(argv)
    for d in (a.sens_dir, a.matrix_dir):
        if not os.path.isdir(d):
            p.error(f"{d} is not a folder")
    for reading in sorted(os.listdir(a.sens_dir)):
        folder = os.path.join(a.sens_dir, reading)
        if os.path.isdir(folder):
            collect_matrix.copy_finished(folder, os.path.join(a.out, reading), links=False)
    v_solid = solid_volume([a.matrix_dir] + [os.path.join(a.sens_dir, r) for r in sorted(os.listdir(a.sens_dir))
                                             if os.path.isdir(os.path.join(a.sens_dir, r))])
    lines, missing, judged, groups, bases = table(a.out, a.matrix_dir, v_solid)
    text = ["# Sensitivity: what the paper leaves unstated", "",
            "Made by `validation/sensitivity_report.py` from `validation/sensitivity.sh`'s runs; "
            "each cell is the matrix case's value -> the reading's (the change). " +
            __doc__.split("\n\n")[3].replace("\n", " "), ""] + lines
    if missing:
        text += ["", "Readings whose matrix case has not finished: " + ", ".join(missing) + "."]
    if judged:
        text += ["", "## Claims 3 and 4 to 10% axial strain", "", __doc__.split("\n\n")[4].replace("\n", " "), ""] + judged
        text += ["", "## The scene's defaults", "", __doc__.split("\n\n")[5].strip().replace("\n", " "), ""]
        text += defaults(groups, bases)
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "README.md"), "w") as f:
        f.write("\n".join(text) + "\n")
    print(os.path.join(a.out, "README.md"))


if __name__ == "__main__":
    main()
