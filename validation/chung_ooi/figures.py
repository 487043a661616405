#!/usr/bin/python3
"""Chung and Ooi's benchmark figures with crumble's points on them.

  figures.py [--curves PROGRAM] DIR

With --curves, runs PROGRAM DIR first (build/bin/chung_ooi_curves: the sweeps as CSV files),
then draws into DIR:
  force_time.png   tests 1 and 2: normal force against time, against Hertz's closed form
  restitution.png  test 3: rebound ratio against the input coefficient of restitution
  oblique.png      test 4: tangential ratio, spin and rebound angle against the incident angle
  spin.png         test 6: the contact point's tangential ratio against 3.5 mu (1 + e) v_n / V_s
  test5.png        test 5: the contact point's recoil and the spin against V_t/(mu V_n)
  test8.png        test 8: beta against 3.5 mu (1 + e) v_n / V_s, and the recoil tangent
and paper_comparison.csv: crumble against the paper's digitised curves of tests 5 and 8
(paper_curves.csv, beside this script), one REPORTED row per digitised point, also printed.
The reference lines are the closed forms (Hertz; the Coulomb impulse in gross sliding), which
the paper's curves follow where they apply. Tests 5 and 8 also carry the paper's curves as
public implementations digitised them; tests 1-4 and 6 do not, there crumble's points stand
alone in the micro-slip range.
"""
import csv
import math
import os
import subprocess
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def hertz_shape(n=2000):
    """F/F_max against t/t_c for Hertz's elastic impact: y'' = -5/4 y^(3/2), y(0) = 0, y'(0) = 1
    (y = overlap/overlap_max, s = t v/overlap_max), integrated with RK4 until y returns to 0."""
    s_c = 2.0 * 1.4716375  # (2/5) B(2/5, 1/2): the duration in these units
    h = s_c / n
    y, p, out = 0.0, 1.0, [(0.0, 0.0)]

    def acc(u):
        return -1.25 * max(u, 0.0) ** 1.5

    for k in range(n):
        k1y, k1p = p, acc(y)
        k2y, k2p = p + 0.5 * h * k1p, acc(y + 0.5 * h * k1y)
        k3y, k3p = p + 0.5 * h * k2p, acc(y + 0.5 * h * k2y)
        k4y, k4p = p + h * k3p, acc(y + h * k3y)
        y += h / 6 * (k1y + 2 * k2y + 2 * k3y + k4y)
        p += h / 6 * (k1p + 2 * k2p + 2 * k3p + k4p)
        out.append(((k + 1) * h / s_c, max(y, 0.0) ** 1.5))
    return out


def force_time(d):
    data = rows(os.path.join(d, "force_time.csv"))
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ref = hertz_shape()
    ax.plot([a for a, _ in ref], [b for _, b in ref], "k-", lw=1.5, label="Hertz (closed form)")
    marks = {"glass": "o", "limestone": "s", "Al alloy": "^", "Mg alloy": "v"}
    for (test, mat) in sorted({(r["test"], r["material"]) for r in data}):
        sel = [r for r in data if r["test"] == test and r["material"] == mat]
        t0 = float(sel[0]["t"])
        dt = float(sel[1]["t"]) - t0
        tc, fmax = float(sel[0]["hertz_duration"]), float(sel[0]["hertz_force"])
        pts = sel[:: max(1, len(sel) // 40)]
        ax.plot([(float(r["t"]) - t0 + dt) / tc for r in pts], [float(r["force"]) / fmax for r in pts],
                marks.get(mat, "o"), mfc="none", label=f"crumble, test {test}, {mat}")
    ax.set_xlabel("t / t_c (Hertz)")
    ax.set_ylabel("F / F_max (Hertz)")
    ax.set_title("Chung and Ooi tests 1 and 2: elastic normal impact")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "force_time.png"), dpi=120)
    plt.close(fig)


def restitution(d):
    data = rows(os.path.join(d, "restitution.csv"))
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.plot([0, 1], [0, 1], "k-", lw=1.5, label="e_out = e_in")
    for mat, mark in (("Al oxide", "o"), ("cast iron", "s")):
        sel = [r for r in data if r["material"] == mat]
        ax.plot([float(r["e_in"]) for r in sel], [float(r["e_out"]) for r in sel], mark, mfc="none",
                label=f"crumble, {mat}")
    ax.set_xlabel("input coefficient of restitution")
    ax.set_ylabel("rebound ratio -v_n'/v_n")
    ax.set_title("Chung and Ooi test 3")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(d, "restitution.png"), dpi=120)
    plt.close(fig)


def oblique(d):
    data = rows(os.path.join(d, "oblique.csv"))
    mu, R, v = 0.092, 0.0025, 3.9
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.3))
    for mat, mark in (("Al oxide", "o"), ("Al alloy", "s")):
        sel = [r for r in data if r["material"] == mat]
        th = [float(r["theta_deg"]) for r in sel]
        axes[0].plot(th, [float(r["e_t"]) for r in sel], mark, mfc="none", label=f"crumble, {mat}")
        axes[1].plot(th, [float(r["spin"]) for r in sel], mark, mfc="none", label=f"crumble, {mat}")
        axes[2].plot(th, [float(r["rebound_deg"]) for r in sel], mark, mfc="none", label=f"crumble, {mat}")
    # Gross sliding (tan theta >= 3.5 mu (1 + e)), with the normal ratio of the runs.
    e = sum(float(r["e_n"]) for r in data) / len(data)
    th = [t / 2 for t in range(2 * 30, 2 * 86)]
    th = [t for t in th if math.tan(math.radians(t)) >= 3.5 * mu * (1 + e)]
    axes[0].plot(th, [1 - mu * (1 + e) / math.tan(math.radians(t)) for t in th], "k-", label="gross sliding")
    axes[1].plot(th, [2.5 * mu * (1 + e) * v * math.cos(math.radians(t)) / R for t in th], "k-",
                 label="gross sliding")
    axes[2].plot(th, [math.degrees(math.atan((math.tan(math.radians(t)) - 3.5 * mu * (1 + e)) / e)) for t in th],
                 "k-", label="gross sliding")
    for ax, y in zip(axes, ("tangential ratio v_t'/v_t", "spin after impact (rad/s)",
                            "rebound angle of the contact point (deg)")):
        ax.set_xlabel("incident angle (deg)")
        ax.set_ylabel(y)
        ax.legend(fontsize=8)
    fig.suptitle("Chung and Ooi test 4: oblique impact at 3.9 m/s, mu = 0.092, e = 0.98")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "oblique.png"), dpi=120)
    plt.close(fig)


def spin(d):
    data = rows(os.path.join(d, "spin.csv"))
    fig, ax = plt.subplots(figsize=(6, 4.5))
    x = [float(r["x"]) for r in data]
    ax.plot([0, 1], [-1, 0], "k-", lw=1.5, label="gross sliding: beta = x - 1")
    ax.plot(x, [float(r["beta"]) for r in data], "o", mfc="none", label="crumble, Al alloy")
    ax.set_xlim(0, max(x) * 1.05)
    ax.set_xlabel("3.5 mu (1 + e) v_n / V_s")
    ax.set_ylabel("beta = -V_s'/V_s")
    ax.set_title("Chung and Ooi test 6: spinning sphere on a plane")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(d, "spin.png"), dpi=120)
    plt.close(fig)


PAPER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "paper_curves.csv")
# The band within which crumble counts as agreeing with a digitised point, set before the
# comparison was drawn: three times the spread of two independent digitisations (test 5: 0.05
# between the Kratos and PySPH readings of the steel and polyethylene curves; test 8: 0.01
# between their readings of the Al alloy's case A).
BAND = {"5": 0.15, "8": 0.03}


def paper(test, quantity):
    with open(PAPER, newline="") as f:
        data = list(csv.DictReader(line for line in f if not line.startswith("#")))
    out = {}
    for r in data:
        if r["test"] == test and r["quantity"] == quantity:
            out.setdefault(r["series"], []).append((float(r["x"]), float(r["y"])))
    if not out:
        sys.exit(f"error: {PAPER} has no rows of test {test}, {quantity}: restore the file from the repository")
    return out


def interpolate(curve, x):
    """crumble's value at x, linear between its two neighbouring points (curve sorted by x); None
    outside the swept range."""
    for (x0, y0), (x1, y1) in zip(curve, curve[1:]):
        if x0 <= x <= x1:
            return y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    return None


def compare(out, test, quantity, series, digitised, curve, sliding):
    """One REPORTED row per digitised point inside crumble's sweep: the paper's value, crumble's,
    the difference and whether it lies within the band; sliding(x) says whether the contact slides
    throughout at x for sure (the contact point still moving forward as the bodies part), where the
    closed form holds and test_chung_ooi judges it."""
    band = BAND[test]
    for x, y in digitised:
        c = interpolate(curve, x)
        if c is None:
            continue
        verdict = "agrees" if abs(c - y) <= band else "differs"
        regime = "gross sliding" if sliding(x) else "micro-slip"
        out.append((test, quantity, series, x, y, c, c - y, band, regime, verdict))
        print(f"REPORTED | test {test}, {series}, {quantity} at x = {x:.3f} ({regime}) | paper {y:.3f} | "
              f"crumble {c:.3f} | difference {c - y:+.3f} | band {band} | {verdict}")


def test5(d, out):
    data = rows(os.path.join(d, "test5.csv"))
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    marks = {"steel": ("o", "tab:blue"), "polyethylene": ("s", "tab:red"), "FEM": ("^", "k")}
    for ax, q in zip(axes, ("recoil", "spin")):
        for series, pts in paper("5", q).items():
            mark, colour = marks[series]
            label = "paper, FEM" if series == "FEM" else f"paper (DEM), {series}"
            ax.plot([a for a, _ in pts], [b for _, b in pts], mark + "--", color=colour, mfc=colour, ms=4, lw=0.8,
                    alpha=0.6, label=label + " (digitised)")
        for mat in ("steel", "polyethylene"):
            sel = [r for r in data if r["material"] == mat]
            curve = [(float(r["x"]), float(r[q])) for r in sel]
            mark, colour = marks[mat]
            ax.plot([a for a, _ in curve], [b for _, b in curve], mark, color=colour, mfc="none",
                    label=f"crumble, {mat}")
            for series, pts in paper("5", q).items():
                if series in (mat, "FEM"):
                    compare(out, "5", q, f"{mat} against the paper's {series}", pts, curve, lambda x: x >= 7.0)
    # Gross sliding with e = 1 and the arm R: recoil = x - 7, spin = -5 (test_chung_ooi adds the
    # arm R - Un/2, 0.3% and 1.1% of the spin).
    xs = [7 + 0.5 * k for k in range(27)]
    axes[0].plot(xs, [x - 7 for x in xs], "k-", lw=1.2, label="gross sliding: x - 7")
    axes[1].plot([5.8, 20], [-5, -5], "k-", lw=1.2, label="gross sliding: -5")
    axes[0].set_ylabel("recoil V_s'/(mu V_n')")
    axes[1].set_ylabel("spin R w'/(mu V_n)")
    for ax in axes:
        ax.set_xlabel("normalised incident angle V_t/(mu V_n)")
        ax.legend(fontsize=7)
    axes[0].set_xlim(0, 14)
    axes[0].set_ylim(-4, 7)
    axes[1].set_xlim(0, 20)
    fig.suptitle("Chung and Ooi test 5: oblique impact at v_n = 5 m/s, mu = 0.3, e = 1, R = 10 um")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "test5.png"), dpi=120)
    plt.close(fig)


def test8(d, out):
    data = rows(os.path.join(d, "test8.csv"))
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    styles = {"Al alloy A": ("o", "tab:blue"), "Al alloy B": ("s", "tab:green"), "nylon": ("^", "tab:red"),
              "Al alloy test 6": ("x", "0.5")}
    digitised = paper("8", "beta")
    for series, pts in digitised.items():
        mark, colour = styles[series]
        label = series.replace(" A", ", case A").replace(" B", ", case B")
        axes[0].plot([a for a, _ in pts], [b for _, b in pts], mark + "--", color=colour, mfc=colour, ms=4, lw=0.8,
                     alpha=0.6, label=f"paper, {label} (digitised)")
    for mat in ("Al alloy", "nylon"):
        for case in ("A", "B"):
            sel = sorted((r for r in data if r["material"] == mat and r["case"] == case), key=lambda r: float(r["x"]))
            mark, colour = styles["nylon" if mat == "nylon" else f"{mat} {case}"]
            # Case A open and large, case B filled and small: crumble's two cases coincide.
            fill, size = ("none", 9) if case == "A" else (colour, 4)
            curve = [(float(r["x"]), float(r["beta"])) for r in sel]
            axes[0].plot([a for a, _ in curve], [b for _, b in curve], mark, color=colour, mfc=fill, ms=size,
                         label=f"crumble, {mat}, case {case}")
            axes[1].plot([float(r["incident_tan"]) for r in sel], [float(r["recoil_tan"]) for r in sel], mark,
                         color=colour, mfc=fill, ms=size, label=f"crumble, {mat}, case {case}")
            ref = "nylon" if mat == "nylon" else f"{mat} {case}"
            compare(out, "8", "beta", f"{mat}, case {case}", digitised[ref], curve, lambda x: x <= 1.0)
    e = sum(float(r["e_n"]) for r in data) / len(data)
    mu = 0.4
    axes[0].plot([0, 1], [-1, 0], "k-", lw=1.2, label="gross sliding: beta = x - 1")
    t0 = 3.5 * mu * (1 + e)
    axes[1].plot([t0, 12], [0, (12 - t0) / e], "k-", lw=1.2, label="gross sliding: (tan - 3.5 mu (1 + e))/e")
    axes[0].set_xlim(0, 25)
    axes[0].set_xlabel("3.5 mu (1 + e) v_n / V_s")
    axes[0].set_ylabel("beta = -V_s'/V_s")
    axes[1].set_xlim(0, 8)
    axes[1].set_ylim(-2, 10)
    axes[1].set_xlabel("tangent of the incident angle V_s/v_n")
    axes[1].set_ylabel("tangent of the recoil angle V_s'/V_n'")
    for ax in axes:
        ax.legend(fontsize=7)
    fig.suptitle("Chung and Ooi test 8: spinning sphere (R 0.1 m) on a sphere of R 0.5 m, 1000 times as dense")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "test8.png"), dpi=120)
    plt.close(fig)


def main(argv):
    args = argv[1:]
    curves = None
    if len(args) >= 2 and args[0] == "--curves":
        curves, args = args[1], args[2:]
    if len(args) != 1:
        sys.exit("usage: figures.py [--curves PROGRAM] DIR (DIR receives the CSV files and the figures)")
    d = args[0]
    os.makedirs(d, exist_ok=True)
    if curves:
        subprocess.run([curves, d], check=True)
    for name in ("force_time.csv", "restitution.csv", "oblique.csv", "spin.csv", "test5.csv", "test8.csv"):
        if not os.path.exists(os.path.join(d, name)):
            sys.exit(f"error: {d}/{name} is missing; run with --curves build/bin/chung_ooi_curves")
    force_time(d)
    restitution(d)
    oblique(d)
    spin(d)
    out = []
    test5(d, out)
    test8(d, out)
    with open(os.path.join(d, "paper_comparison.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["test", "quantity", "series", "x", "paper", "crumble", "difference", "band", "regime", "verdict"])
        w.writerows(out)
    for name in ("force_time.png", "restitution.png", "oblique.png", "spin.png", "test5.png", "test8.png"):
        size = os.path.getsize(os.path.join(d, name))
        if size < 10000:
            sys.exit(f"error: {d}/{name} has {size} bytes: the figure is empty")
        print(f"wrote {d}/{name} ({size} bytes)")


if __name__ == "__main__":
    main(sys.argv)
