#!/usr/bin/python3
"""Run time against error: reads the harness's files (runs.csv, rows/NAME.csv from
build/bin/pareto), writes validation/pareto/results.csv and pareto.png, and prints the README's
tables in Markdown.

Errors of a variant against the reference `ref` (dt_safety 0.2, no scaling), on the axial
strain grid 0.25%, 0.5%, ..., up to the variant's end (5%, or 1% for the short checks):
  e_q   = RMS(q - q_ref) / max(q_ref)             (relative to the peak deviator)
  e_v   = RMS(eps_v - eps_v_ref)                  (strain, absolute)
  e_Bb  = RMS(B_b - B_b_ref)                      (absolute)
  dB_r  = B_r - B_r_ref at the end strain         (absolute)
  res   = |E residual| / |E_boundary| at the last row (the variant's own ledger)
Each curve is interpolated linearly in eps_a between its history rows.

  /usr/bin/python3 validation/pareto/plot.py [--data build/pareto] [--out validation/pareto]
"""
import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

GRID_STEP = 0.0025  # axial strain between error samples (0.25%)
BONDS = 7238  # N_p of scenes/small_triaxial.toml (`crumble check`): one bond is 1 / N_p of B_b
COLUMNS = ["q", "eps_v", "B_b", "B_r", "E_residual", "sigma_1", "sigma_3"]


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def load(data):
    runs = {r["name"]: r for r in read_csv(os.path.join(data, "runs.csv"))}
    rows = {}
    for name in runs:
        raw = read_csv(os.path.join(data, "rows", name + ".csv"))
        rows[name] = {k: np.array([float(r[k]) for r in raw]) for k in raw[0]}
    return runs, rows


def at(rows, key, eps):
    return np.interp(eps, rows["eps_a"], rows[key])


def errors(var, ref, end):
    """Errors of curve `var` against `ref` on the grid up to strain `end`."""
    grid = np.arange(1, int(round(end / GRID_STEP)) + 1) * GRID_STEP
    q_ref = at(ref, "q", grid)
    rms = lambda d: float(np.sqrt(np.mean(d * d)))  # noqa: E731
    return {
        "e_q": rms(at(var, "q", grid) - q_ref) / float(q_ref.max()),
        "e_v": rms(at(var, "eps_v", grid) - at(ref, "eps_v", grid)),
        "e_Bb": rms(at(var, "B_b", grid) - at(ref, "B_b", grid)),
        "dB_r": float(at(var, "B_r", end) - at(ref, "B_r", end)),
        "res": abs(var["E_residual"][-1]) / abs(var["E_boundary"][-1]),
    }


def identical(var, base):
    """Over the rows both runs wrote (same step): how many differ in any column, how many were
    compared, and the largest |q - q_base| / max q_base."""
    common, iv, ib = np.intersect1d(var["step"], base["step"], return_indices=True)
    differ = np.zeros(len(common), dtype=bool)
    for k in COLUMNS:
        differ |= var[k][iv] != base[k][ib]
    dq = float(np.max(np.abs(var["q"][iv] - base["q"][ib]))) / float(np.max(base["q"][ib]))
    return int(differ.sum()), len(common), dq


def pareto_front(points):
    """Indices of the non-dominated points of (cost, error), by rising cost."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], float("inf")
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default="build/pareto")
    ap.add_argument("--out", default=os.path.dirname(os.path.abspath(__file__)))
    args = ap.parse_args()
    runs, rows = load(args.data)
    ref = rows["ref"]
    end_full = float(runs["ref"]["axial_strain"])

    table = []
    for name, r in runs.items():
        end = float(r["axial_strain"])
        e = errors(rows[name], ref, end)
        row = dict(name=name, knob=r["knob"], value=r["value"], strain_end=end,
                   steps=int(r["steps"]), cpu_s=float(r["cpu_s"]), dt=float(r["dt"]),
                   inertial_number=float(r["inertial_number"]), **e)
        row["cpu_s_5pct"] = row["cpu_s"] if end == end_full else float("nan")
        row["rows_differing"], row["common_rows"], row["dq_vs_default"] = 0, 0, float("nan")
        if name.startswith(("skin", "hist")) and "dt0.8" in rows:
            # Same dt as the default: compare bit for bit over the rows both wrote, and scale
            # the default's CPU at 5% by the CPU ratio over the same steps.
            base = rows["dt0.8"]
            row["rows_differing"], row["common_rows"], row["dq_vs_default"] = identical(rows[name], base)
            last = rows[name]["step"][-1]
            base_cpu = np.interp(last, base["step"], base["cpu_s"])
            row["cpu_s_5pct"] = row["cpu_s"] / base_cpu * float(runs["dt0.8"]["cpu_s"])
        if name == "floor" and "dt0.8" in rows:
            # The chaotic floor: the perturbed default against the default itself.
            f = errors(rows[name], rows["dt0.8"], end)
            row.update({k + "_vs_default": v for k, v in f.items()})
        table.append(row)

    keys = ["name", "knob", "value", "strain_end", "steps", "dt", "cpu_s", "cpu_s_5pct",
            "inertial_number", "e_q", "e_v", "e_Bb", "dB_r", "res", "common_rows",
            "rows_differing", "dq_vs_default"]
    with open(os.path.join(args.out, "results.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(keys)
        for r in table:
            w.writerow([f"{r[k]:.6g}" if isinstance(r[k], float) else r[k] for k in keys])

    # Convergence on the short range: each run's first 1% against the reference's.
    short = float(runs["conv_dt0.1"]["axial_strain"]) if "conv_dt0.1" in runs else 0.01
    conv = []
    for name in ["conv_dt0.1", "dt0.4", "dt0.6", "dt0.8", "dt1"]:
        if name in rows:
            conv.append((name, errors(rows[name], ref, short)))
    if "floor" in rows and "dt0.8" in rows:
        conv.append(("floor vs dt0.8", errors(rows["floor"], rows["dt0.8"], short)))

    print("| variant | knob = value | steps | CPU s (5%) | I | e_q | e_v | e_Bb | dB_r | residual |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in table:
        if r["strain_end"] != end_full:
            continue
        print(f"| {r['name']} | {r['knob']} = {r['value']} | {r['steps']} | {r['cpu_s']:.0f} | "
              f"{r['inertial_number']:.2g} | {r['e_q']:.3g} | {r['e_v']:.2g} | {r['e_Bb']:.2g} | "
              f"{r['dB_r']:+.2g} | {r['res']:.2g} |")
    fl = next((r for r in table if r["name"] == "floor"), None)
    if fl and "e_q_vs_default" in fl:
        print(f"\nfloor vs dt0.8 (same settings, ball 0 moved by 1e-9 r): e_q {fl['e_q_vs_default']:.3g}, "
              f"e_v {fl['e_v_vs_default']:.2g}, e_Bb {fl['e_Bb_vs_default']:.2g}, "
              f"dB_r {fl['dB_r_vs_default']:+.2g}")
    print(f"\nFirst {100 * short:g}% of axial strain against the reference's:\n")
    print("| variant | e_q | e_v | e_Bb | dB_r |")
    print("|---|---|---|---|---|")
    for name, e in conv:
        print(f"| {name} | {e['e_q']:.3g} | {e['e_v']:.2g} | {e['e_Bb']:.2g} | {e['dB_r']:+.2g} |")
    print("\nSkin (dt held at the default's) and history interval, to the short strain, against dt0.8:\n")
    print("| variant | steps | CPU s (short) | CPU s at 5% (scaled) | rows compared | rows differing | max dq/q_max |")
    print("|---|---|---|---|---|---|---|")
    for r in table:
        if r["name"].startswith(("skin", "hist")):
            print(f"| {r['name']} | {r['steps']} | {r['cpu_s']:.1f} | {r['cpu_s_5pct']:.0f} | "
                  f"{r['common_rows']} | {r['rows_differing']} | {r['dq_vs_default']:.2g} |")

    # The figure: each error against CPU time, one marker per knob, the Pareto front of the
    # 5% runs (the reference, error 0 by definition, is the dotted vertical line; the
    # perturbed default is not an option but the floor, drawn as the dashed line).
    full = [r for r in table if r["strain_end"] == end_full and r["name"] not in ("ref", "floor")]
    knobs = sorted({r["knob"] for r in full})
    markers = dict(zip(knobs, "os^Dvx*"))
    panels = [("e_q", "RMS |q - q_ref| / max q_ref"), ("e_v", "RMS |eps_v - eps_v_ref|"),
              ("e_Bb", "RMS |B_b - B_b_ref|"), ("dB_r", "|B_r - B_r_ref| at 5%"),
              ("res", "|energy residual| / E_boundary")]
    fig, axes = plt.subplots(2, 3, figsize=(15, 9))
    for ax, (key, label) in zip(axes.flat, panels):
        pts = [(r["cpu_s"], abs(r[key])) for r in full]
        for knob in knobs:
            sel = [r for r in full if r["knob"] == knob]
            ax.scatter([r["cpu_s"] for r in sel], [max(abs(r[key]), 1e-12) for r in sel],
                       marker=markers[knob], label=knob, s=45)
            for r in sel:
                ax.annotate(r["value"], (r["cpu_s"], max(abs(r[key]), 1e-12)), fontsize=7,
                            xytext=(3, 3), textcoords="offset points")
        if key != "res":
            front = pareto_front(pts)
            ax.step([pts[i][0] for i in front], [max(pts[i][1], 1e-12) for i in front],
                    where="post", color="k", lw=1, alpha=0.6, label="Pareto front")
            ax.axvline(float(runs["ref"]["cpu_s"]), color="k", ls=":", lw=1, label="reference")
            if fl and abs(fl.get(key + "_vs_default", 0.0)) > 0.0:
                ax.axhline(abs(fl[key + "_vs_default"]), color="r", ls="--", lw=1,
                           label="chaotic floor")
        if key == "e_Bb":
            ax.axhline(1.0 / BONDS, color="g", ls="-.", lw=1, label="one bond")
            ax.legend(fontsize=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("CPU time of the shearing stage to 5% axial strain, s")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
    axes.flat[0].legend(fontsize=7)
    ax = axes.flat[5]
    for name in ["ref", "dt0.8", "v0.025", "v0.1", "v0.2", "ds10", "ds100"]:
        if name in rows:
            ax.plot(100 * rows[name]["eps_a"], rows[name]["q"] / 1e6, label=name, lw=1)
    ax.set_xlabel("axial strain, %")
    ax.set_ylabel("q, MPa")
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
    fig.suptitle("crumble, scenes/small_triaxial.toml, shearing to 5%: error against run time")
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "pareto.png"), dpi=110)


if __name__ == "__main__":
    main()
