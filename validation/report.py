#!/usr/bin/python3
"""validation/REPORT.md from crumble run folders: the paper's figures and its 12 claims.

    /usr/bin/python3 validation/report.py RUNS_DIR [--out validation/REPORT.md]
        [--figures-dir validation/figures] [--scene-of RUN=SCENE ...] [--include TITLE=README ...]

Run folders in RUNS_DIR: s<stress>_mu<mu>[_uncrushable] (validation/run_matrix.sh) and
small_mu<mu> (the earlier sweep of scenes/small_triaxial.toml). A run counts when its
summary.json says "status": "completed"; any other folder with a history.csv is listed as in
progress. Every number in the report is computed here from history.csv, psd.csv, summary.json,
the logs and the scene files; the criteria of the claims are fixed in CLAIMS below.
--scene-of names the scene of an unfinished run whose log does not say it yet. --include adds
another report's README (the sensitivity readings', the size study's) as a section TITLE, its
links made relative to the report.
Needs Debian's python3-numpy and python3-matplotlib (viz/figures.py draws the figures).
"""
import argparse
import csv
import datetime
import gzip
import json
import os
import re
import statistics
import subprocess
import sys
import tomllib

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAPER_SCENE = "scenes/paper_triaxial.toml"
SMALL_SCENE = "scenes/small_triaxial.toml"
# The paper's matrix (section 2.2): confining stresses (Pa) and inter-particle frictions.
MATRIX_STRESSES = (400e3, 600e3, 800e3, 1000e3)
MATRIX_FRICTIONS = (0.2, 0.4, 0.6, 0.8)
SMOOTH = 0.0025  # half-width (axial strain) of the running mean for peak/end q, q/p: see Method
SOFTENING = 0.90  # softening: q at the end below 90% of peak q
ELASTIC = 0.01  # a fragment size change below 1% is elastic shortening, not breakage (claim 8)
CASE_RE = re.compile(r"^s(?P<stress>[0-9.]+(?:e[0-9]+)?)_mu(?P<mu>[0-9.]+)(?P<unc>_uncrushable)?$")
SMALL_RE = re.compile(r"^small_mu(?P<mu>[0-9.]+)$")


def read_csv(path):
    """(header, rows) of a CSV file or its .gz form; a last row cut short by a killed run is dropped."""
    if not os.path.isfile(path) and os.path.isfile(path + ".gz"):
        path += ".gz"
    with (gzip.open(path, "rt", newline="") if path.endswith(".gz") else open(path, newline="")) as f:
        rows = list(csv.reader(f))
    body = rows[1:]
    if body and len(body[-1]) != len(rows[0]):
        body.pop()
    # Earlier builds named the stored terms' changes E_strain, E_bond, E_kinetic.
    earlier = {"E_strain": "dE_strain", "E_bond": "dE_bond", "E_kinetic": "dE_kinetic"}
    return [earlier.get(name, name) for name in rows[0]], body


class Run:
    """One run folder: name, friction, stress, crushable, its scene and the shear-stage columns."""

    def __init__(self, folder, mu, stress, crushable, scene_of):
        self.folder, self.name = folder, os.path.basename(folder)
        self.log = folder + ".log"
        self.summary = None
        if os.path.isfile(os.path.join(folder, "summary.json")):
            with open(os.path.join(folder, "summary.json")) as f:
                self.summary = json.load(f)
        self.completed = bool(self.summary) and self.summary.get("status") == "completed"
        self.scene = scene_path((self.summary or {}).get("scene") or self.log_scene() or scene_of.get(self.name))
        self.spec = load_scene(self.scene)
        shear = self.stage("shear") or {}
        self.mu = shear.get("friction", mu)  # summary.json's value when it records one
        self.stress = stress if stress is not None else self.spec_stress()
        self.crushable = crushable if crushable is not None else self.spec_breakable()
        header, rows = read_csv(os.path.join(folder, "history.csv"))
        self.stages = [r[header.index("stage")] for r in rows]
        # An empty field (a quantity that does not apply, or the ledger off) is NaN.
        self.all = {h: np.array([float(r[k] or "nan") for r in rows]) for k, h in enumerate(header) if h != "stage"}
        keep = np.array([s == "shear" for s in self.stages], dtype=bool)
        self.c = {h: v[keep] for h, v in self.all.items()}
        self.psd = read_psd(os.path.join(folder, "psd.csv"))

    def stage(self, name):
        return next((s for s in (self.summary or {}).get("stages", []) if s["name"] == name), None)

    def log_scene(self):
        if os.path.isfile(self.log):
            with open(self.log, errors="replace") as f:
                for line in f:
                    if line.startswith("scene "):
                        return line.split(None, 1)[1].strip()
        return None

    def spec_stress(self):
        st = [s for s in (self.spec or {}).get("stage", []) if s.get("kind") == "triaxial"]
        return float(st[0]["confining_stress"]) if st else None

    def spec_breakable(self):
        return bool((self.spec or {}).get("bond_material", [{}])[0].get("breakable", True))

    def log_rates(self):
        """steps/s of the log's progress lines of the latest stage (crumble prints one every 30 s)."""
        if not os.path.isfile(self.log):
            return None, []
        found = re.findall(r"^\[(\w+)\] step \d+, (\d+) steps/s", open(self.log, errors="replace").read(), re.M)
        if not found:
            return None, []
        last = found[-1][0]
        return last, [float(r) for s, r in found if s == last]


def scene_path(path):
    """A scene inside the repository by its repository-relative path, however it was given."""
    if path and os.path.isabs(path) and os.path.commonpath([path, REPO]) == REPO:
        return os.path.relpath(path, REPO)
    return path


def stage_seconds(summary):
    """Wall time of a run's stages over every process that ran them (a resumed or prepared run's
    summary.json gives each stage's whole time; wall_seconds is the last process's alone)."""
    return sum(st["seconds"] for st in summary["stages"])


def load_scene(path):
    if not path:
        return None
    full = path if os.path.isabs(path) else os.path.join(REPO, path)
    try:
        with open(full, "rb") as f:
            return tomllib.load(f)
    except OSError:
        return None


def read_psd(path):
    """psd.csv -> [(strain, D ascending, passing)] sorted by strain, [] if absent."""
    if not os.path.isfile(path):
        return []
    header, rows = read_csv(path)
    blocks = {}
    for r in rows:
        row = dict(zip(header, map(float, r)))
        blocks.setdefault(row["strain"], []).append((row["D"], row["passing"]))
    return [(s, np.array([p[0] for p in sorted(b)]), np.array([p[1] for p in sorted(b)]))
            for s, b in sorted(blocks.items())]


def find_runs(runs_dir, scene_of):
    runs = []
    for name in sorted(os.listdir(runs_dir)):
        folder = os.path.join(runs_dir, name)
        if name.startswith("prep_") or not any(
                os.path.isfile(os.path.join(folder, f)) for f in ("history.csv", "history.csv.gz")):
            continue  # a preparation is not a case: its rows open every case sheared from it
        m, s = CASE_RE.match(name), SMALL_RE.match(name)
        if m:
            runs.append(Run(folder, float(m["mu"]), float(m["stress"]), not m["unc"], scene_of))
        elif s:  # the sweep made before run_matrix.sh: its scene unless the run names another
            runs.append(Run(folder, float(s["mu"]), None, None, {name: SMALL_SCENE, **scene_of}))
        else:
            runs.append(Run(folder, None, None, None, scene_of))
    return runs


# ---- measures on one run's shear rows -------------------------------------------------------

def smooth(run, col):
    """Running mean of a column over rows within +-SMOOTH axial strain (the DEM signal of q is
    noisy at the 1e-3 strain scale; peaks and end values are taken from the mean)."""
    e, y = np.maximum.accumulate(run.c["axial_strain"]), run.c[col]
    lo, hi = np.searchsorted(e, e - SMOOTH, "left"), np.searchsorted(e, e + SMOOTH, "right")
    cs = np.concatenate([[0.0], np.cumsum(y)])
    return (cs[hi] - cs[lo]) / (hi - lo)


def at_strain(run, col, strain):
    return float(np.interp(strain, run.c["axial_strain"], run.c[col]))


def end(run, col):
    return float(run.c[col][-1])


def psd_change(run):
    """(D at the largest increase of passing, max dF, half-max band lo, hi, strains) between the
    first and the last psd.csv snapshot: dF(D) = F_last(D) - F_first((1 + ELASTIC) D), F the
    steps-post passing (sizes in m), so a fragment that only shortened elastically is no change."""
    (s0, d0, f0), (s1, d1, f1) = run.psd[0], run.psd[-1]
    grid = np.geomspace(min(d0[0], d1[0]), max(d0[-1], d1[-1]), 2000)
    F = lambda d, f, x: np.where(x >= d[0], f[np.clip(np.searchsorted(d, x, "right") - 1, 0, None)], 0.0)
    dF = F(d1, f1, grid) - F(d0, f0, (1.0 + ELASTIC) * grid)
    k = int(np.argmax(dF))
    band = grid[dF >= 0.5 * dF[k]]
    return grid[k], dF[k], band[0], band[-1], s0, s1


def inside_share(lo, hi, a=0.6e-3, b=3.6e-3):
    """Share of the log-width of [lo, hi] that lies inside [a, b]."""
    if hi <= lo:
        return float(a <= lo <= b)
    return max(0.0, np.log(min(hi, b) / max(lo, a))) / np.log(hi / lo)


def psd_fines(run):
    """Fragments of the last snapshot finer than 0.99 x the smallest initial size (new for sure;
    1% allows for elastic shortening): (mass fraction, sizes holding 5% and 95% of that mass)."""
    (_, d0, _), (_, d1, f1) = run.psd[0], run.psd[-1]
    w = np.diff(np.concatenate([[0.0], f1]))
    keep = d1 < (1.0 - ELASTIC) * d0[0]
    if not keep.any():
        return 0.0, None, None
    cum = np.cumsum(w[keep]) / w[keep].sum()
    return float(w[keep].sum()), d1[keep][np.searchsorted(cum, 0.05)], d1[keep][np.searchsorted(cum, 0.95)]


def e_at_bb(run, target):
    """E_friction where B_b first reaches target (linear between the two rows around it)."""
    bb, ef = run.c["bond_broken_ratio"], run.c["E_friction"]
    i = int(np.argmax(bb >= target))
    if i == 0:
        return float(ef[0])
    return float(np.interp(target, [bb[i - 1], bb[i]], [ef[i - 1], ef[i]]))


def rises(values):
    return all(b > a for a, b in zip(values, values[1:]))


def falls(values):
    return all(b < a for a, b in zip(values, values[1:]))


def listing(runs, values, fmt):
    return "; ".join(f"mu {r.mu:g}: {fmt(v)}" for r, v in zip(runs, values))


pct = lambda v: f"{100 * v:.3g}%"
kpa = lambda v: f"{v / 1e3:.4g} kPa"
mj = lambda v: f"{1e3 * v:.4g} mJ"
mm = lambda v: f"{1e3 * v:.3g} mm"


def verdict(ok):
    return "reproduced" if ok else "not reproduced"


# ---- the 12 claims: each returns (measured, verdict, note) for one sweep --------------------

def order_share(runs, col):
    """At how many axial strains (every 0.5% from 1% to the shortest run's end) the running
    mean of col rises strictly with mu."""
    top = min(r.c["axial_strain"][-1] for r in runs)
    grid = np.arange(0.01, top + 1e-12, 0.005)
    ms = [smooth(r, col) for r in runs]
    hits = sum(rises([float(np.interp(g, r.c["axial_strain"], m)) for r, m in zip(runs, ms)]) for g in grid)
    return f"{hits} of {len(grid)}"


def noise(runs, col):
    """Fluctuation of col about its running mean past 1% strain, relative to its peak (max over runs)."""
    out = []
    for r in runs:
        keep = r.c["axial_strain"] > 0.01
        out.append(float(np.std((r.c[col] - smooth(r, col))[keep]) / np.max(smooth(r, col))))
    return max(out)


def height_note(runs):
    """Specimen height at the end against the largest initial fragment (a late rise of q when a
    few agglomerates span the height would be a size effect of the specimen)."""
    r = runs[0]
    if not r.psd or not r.stage("isotropic"):
        return ""
    h = r.spec["specimen"]["box"][2] * (1 - r.stage("isotropic")["final"]["axial_strain"]) * (1 - end(r, "axial_strain"))
    dmax = r.psd[0][1][-1]
    return (f"; at the end the specimen is {mm(h)} high, {h / dmax:.1f} times the largest agglomerate "
            f"({mm(dmax)}), so a few agglomerates span it")


def claim_peak(col, unit, what):
    def claim(runs, unc):
        peaks = [float(np.max(smooth(r, col))) for r in runs]
        where = [float(r.c["axial_strain"][np.argmax(smooth(r, col))]) for r in runs]
        ok = rises(peaks)
        measured = (f"peak {what}: " + "; ".join(f"mu {r.mu:g}: {unit(v)} at eps_a {pct(w)}" for r, v, w
                                                 in zip(runs, peaks, where))
                    + f"; rising with mu at {order_share(runs, col)} axial strains")
        drops = [f"from mu {a.mu:g} to {b.mu:g} by {pct(1 - pb / pa)}" for a, b, pa, pb
                 in zip(runs, runs[1:], peaks, peaks[1:]) if pb <= pa]
        note = "" if ok else (f"the peak falls {', '.join(drops)}, against a fluctuation of {what} about its running "
                              f"mean of {pct(noise(runs, col))} of the peak; sphere assemblies are known to gain little "
                              "peak strength at high friction, where rolling replaces sliding, and "
                              f"{agglomerates(runs[0].scene)} agglomerates make few force chains" + height_note(runs))
        return measured, verdict(ok), note
    return claim


def claim3(runs, unc):
    ratio = [float(smooth(r, "q")[-1] / np.max(smooth(r, "q"))) for r in runs]
    soft = [x < SOFTENING for x in ratio]
    ok = soft == [r.mu >= 0.6 for r in runs]
    kinds = ["softening" if s else "hardening" for s in soft]
    measured = "q_end / q_peak: " + "; ".join(
        f"mu {r.mu:g}: {x:.3f} ({k}" + ("" if k == ("softening" if r.mu >= 0.6 else "hardening") else ", the paper: "
                                       + ("softening" if r.mu >= 0.6 else "hardening")) + ")"
        for r, x, k in zip(runs, ratio, kinds))
    wrong = [r for r, s in zip(runs, soft) if s != (r.mu >= 0.6)]
    note = "" if ok else (", ".join(f"mu {r.mu:g} " + ("softens" if r.mu < 0.6 else "still hardens") for r in wrong)
                          + f"; the runs end at {pct(min(end(r, 'axial_strain') for r in runs))} axial strain and q "
                          f"fluctuates by {pct(noise(runs, 'q'))} of its peak about its running mean" + height_note(runs))
    return measured, verdict(ok), note


def claim4(runs, unc):
    parts, ok = [], True
    for r in runs:
        ea, ev = r.c["axial_strain"], r.c["volumetric_strain"]
        i = int(np.argmax(ev))
        neg = np.nonzero(ev[i:] < 0)[0]
        cross = pct(ea[i + neg[0]]) if neg.size else "never"
        good = bool(ev[i] > 0 and 0.01 <= ea[i] <= 0.03 and ev[-1] < ev[i])
        ok &= good
        parts.append(f"mu {r.mu:g}: eps_v peaks at {pct(ev[i])} at eps_a {pct(ea[i])}, negative from {cross}"
                     + (" (ok)" if good else " (no)"))
    cross = [r.c["axial_strain"][np.argmax(r.c["volumetric_strain"]):][
        r.c["volumetric_strain"][np.argmax(r.c["volumetric_strain"]):] < 0] for r in runs]
    first = [float(c[0]) for c in cross if c.size]
    note = "" if ok else ("contraction ends outside the 1-3% band taken for the paper's ~2%"
                          + (f"; eps_v turns negative (net dilation, another reading of the paper's 'turn to swell') "
                             f"at {pct(min(first))}-{pct(max(first))}" if first else "")
                          + f"; the paper's {agglomerates(PAPER_SCENE)} agglomerates may compact longer than "
                          f"these {agglomerates(runs[0].scene)}")
    return "; ".join(parts), verdict(ok), note


def claim5(runs, unc):
    ev = [end(r, "volumetric_strain") for r in runs]
    ok = falls(ev)
    note = ""
    return "eps_v at the end (compression +): " + listing(runs, ev, pct), verdict(ok), note


def broke(runs):
    return "; ".join(f"mu {r.mu:g}: {r.stage('shear')['bonds_broken']} of {r.stage('shear')['bonds_intact_at_start']}"
                     for r in runs)


def claim6(runs, unc):
    bb, br, bh = ([end(r, c) for r in runs] for c in ("bond_broken_ratio", "breakage_index", "breakage_index_hardin"))
    ok = rises(bb) and rises(br)
    measured = (f"B_b: {listing(runs, bb, pct)}. B_r (Eq. 2): {listing(runs, br, pct)}. "
                f"B_r (Hardin, log D; not judged): {listing(runs, bh, pct)}")
    note = "" if ok else f"few bonds break (broken during shearing: {broke(runs)})"
    return measured, verdict(ok), note


SLIGHTLY = 1.5  # claim 7: "a little higher" read as B_r < B_b <= 1.5 B_r
CHECK_STRAINS = (0.05, 0.10, 0.20)  # claim 7's axial strains (those a run reaches)


def claim7(runs, unc):
    frac = [float(np.mean(r.c["bond_broken_ratio"] >= r.c["breakage_index"])) for r in runs]
    parts, ok = [], all(f >= 0.95 for f in frac)
    for r in runs:
        at = [e for e in CHECK_STRAINS if e <= end(r, "axial_strain") + 5e-4]  # the last row: a step short
        ratios = [(e, at_strain(r, "bond_broken_ratio", e), at_strain(r, "breakage_index", e)) for e in at]
        good = [bool(br > 0 and br < bb <= SLIGHTLY * br) for _, bb, br in ratios]
        ok &= bool(good) and all(good)
        parts.append(f"mu {r.mu:g}: " + ", ".join(
            f"at {pct(e)} {pct(bb)} / {pct(br)} = " + (f"{bb / br:.2f}" if br > 0 else "inf") + (" ok" if g else " no")
            for (e, bb, br), g in zip(ratios, good)))
    measured = (f"rows with B_b >= B_r: {listing(runs, frac, pct)}; B_b / B_r (Eq. 2): " + "; ".join(parts))
    below = [(r.c["bond_broken_ratio"] < r.c["breakage_index"]) for r in runs]
    note = "" if ok else ("rows with B_b < B_r: " + "; ".join(
        f"mu {r.mu:g}: {int(b.sum())}, {int((b & (r.c['bond_broken_ratio'] == 0)).sum())} of them before any break"
        for r, b in zip(runs, below)) + ". Before any break B_r moves with the elastic change of the fragment "
        f"sizes D = L_max + 2r; after breaks, with so few of them ({broke(runs)}), one break that splits a "
        "fragment may lower the mean size by more than the 1/N_p it adds to B_b")
    return measured, verdict(ok), note


def claim8(runs, unc):
    if not all(len(r.psd) >= 2 for r in runs):
        return "a run has fewer than two psd.csv snapshots", "not measured", ""
    ch = [psd_change(r) for r in runs]
    ok = all(c[1] > 0 and inside_share(c[2], c[3]) >= 0.5 for c in ch)
    asked = runs[0].spec.get("output", {}).get("psd_at_strain", [])
    measured = (f"between eps_a {pct(ch[0][4])} and {pct(ch[0][5])} (the scene asks for snapshots at "
                f"{', '.join(pct(x) for x in asked)}; psd.csv has {', '.join(pct(x[0]) for x in runs[0].psd)}): "
                + "; ".join(f"mu {r.mu:g}: largest rise of passing {pct(c[1])} at D = {mm(c[0])}, "
                            f"at least half of it over {mm(c[2])}-{mm(c[3])} ({pct(inside_share(c[2], c[3]))} "
                            "of that band inside 0.6-3.6 mm)" for r, c in zip(runs, ch)))
    fines = [psd_fines(r) for r in runs]
    measured += (". New fragments finer than the smallest initial agglomerate: " + "; ".join(
        f"mu {r.mu:g}: {pct(f[0])} of the mass" + (f", 5-95% of it at {mm(f[1])}-{mm(f[2])}" if f[1] else "")
        for r, f in zip(runs, fines)))
    d0 = runs[0].psd[0][1]
    note = (f"the change is small (the new fragments above); the initial agglomerates span {mm(d0[0])}-{mm(d0[-1])}, "
            f"their balls {mm(d0[0] / 5)}-{mm(d0[-1] / 5)} (D/5), so the new fragments are single balls and small "
            "chips, and the band's upper end may be the size of the agglomerates that lost them. With the paper's "
            "sizes any breakage puts the rise near this band: the test has little power")
    return measured, verdict(ok), note


def claim9(runs, unc):
    parts, ok = [], True
    for r in runs:
        if r.c["axial_strain"][-1] < 0.03:
            return "a run ends before 3% axial strain", "not measured", ""
        d = lambda *cols: sum(end(r, c) - at_strain(r, c, 0.03) for c in cols)
        ef, stored = d("E_friction"), d("dE_strain", "dE_bond", "dE_kinetic")
        viscous = ("E_viscous",) if "E_viscous" in r.c else ()  # dashpots, in files that have the column
        ed, ew = d("E_damping", *viscous, "E_bond_released", "E_contact_released", "energy_residual"), d("E_boundary")
        good = bool(ef > 0 and ef > ed and abs(stored) <= 0.2 * ef)
        ok &= good
        parts.append(f"mu {r.mu:g}: dE_f {mj(ef)}, d(E_c+E_pb+E_k) {mj(stored)}, dE_d {mj(ed)}, dE_w {mj(ew)}"
                     + (" (ok)" if good else " (no)"))
    note = "" if ok else "local damping (0.7, MODEL (4); the paper states none) takes a large share of the work"
    return "increments from 3% to the end: " + "; ".join(parts), verdict(ok), note


def claim10(runs, unc):
    ratio = [end(r, "E_friction") / end(r, "E_boundary") for r in runs]
    ok = falls(ratio)
    return "E_f / E_w at the end: " + listing(runs, ratio, lambda v: f"{v:.3f}"), verdict(ok), ""


def claim11(runs, unc):
    peak = lambda g: g[int(np.argmax([end(r, "E_friction") for r in g]))].mu
    measured = "crushable E_f at the end: " + listing(runs, [end(r, "E_friction") for r in runs], mj)
    measured += f" (largest at mu {peak(runs):g})"
    ef = sorted((end(r, "E_friction") for r in runs), reverse=True)
    if [r.mu for r in unc] != [r.mu for r in runs]:  # judged only over the same frictions
        crush_ok = 0.4 <= peak(runs) <= 0.6
        have = ", ".join(f"{r.mu:g}" for r in unc)
        return (measured + (f"; uncrushable runs at mu {have} only" if have else "; no uncrushable run yet"),
                "not measured",
                f"crushable half alone: largest at mu {peak(runs):g}, " + ("inside" if crush_ok else "outside")
                + f" the paper's 0.4-0.6 (the next is {pct(1 - ef[1] / ef[0])} lower)")
    measured += "; uncrushable: " + listing(unc, [end(r, "E_friction") for r in unc], mj) + f" (largest at mu {peak(unc):g})"
    ok = 0.4 <= peak(runs) <= 0.6 <= peak(unc) <= 0.8 and peak(runs) < peak(unc)
    return measured, verdict(ok), ""


def claim12(runs, unc):
    target = min(end(r, "bond_broken_ratio") for r in runs)
    if target <= 0:
        return "a run breaks no bond", "not measured", ""
    at = [e_at_bb(r, target) for r in runs]
    half = [e_at_bb(r, 0.5 * target) for r in runs]
    ok = falls(at)
    measured = (f"E_f at B_b = {pct(target)} (the largest reached by all): {listing(runs, at, mj)}; "
                f"at B_b = {pct(0.5 * target)}: {listing(runs, half, mj)}")
    step = 1.0 / max(r.stage("shear")["bonds_intact_at_start"] for r in runs)
    note = "" if ok else (f"the common B_b is small (broken during shearing: {broke(runs)}); B_b rises in steps of "
                          f"1/N_p = {pct(step)}, so E_f at a given B_b is set by when single bonds break")
    return measured, verdict(ok), note


CLAIMS = [
    ("peak q rises with mu", "the peak of the running-mean q (Method) rises strictly with mu", claim_peak("q", kpa, "q")),
    ("q/p rises with mu", "as 1, for q/p", claim_peak("stress_ratio", lambda v: f"{v:.3f}", "q/p")),
    ("hardening at mu 0.2, 0.4, softening at 0.6, 0.8",
     f"softening: running-mean q at the end below {SOFTENING:.0%} of its peak, else hardening", claim3),
    ("contraction first, dilation after ~2% axial strain",
     "every run: eps_v peaks above 0 at an axial strain within 1-3%, and falls after", claim4),
    ("dilation rises with mu", "eps_v at the end falls strictly with mu", claim5),
    ("B_b and B_r rise with mu", "end values of B_b and B_r (Eq. 2) rise strictly", claim6),
    ("B_b slightly above B_r", "every run: B_b >= B_r (Eq. 2) in at least 95% of the rows, and at each of 5%, 10% "
     f"and 20% axial strain it reaches B_r < B_b <= {SLIGHTLY:g} B_r (\"a little higher\")", claim7),
    ("the PSD changes most between 0.6 and 3.6 mm",
     "every run: at least half (log D) of the band where passing rises by at least half its largest rise "
     "(first to last psd.csv snapshot, elastic shortening discounted) lies in 0.6-3.6 mm", claim8),
    ("past ~3% strain friction dissipation grows and dominates while the stored terms level off",
     "every run, from 3% to the end: dE_f > 0, dE_f > dE_d (damping + released + residual, the paper's E_d), "
     "and |d(E_c + E_pb + E_k)| <= 0.2 dE_f", claim9),
    ("E_friction / E_boundary falls as mu rises", "end values fall strictly", claim10),
    ("the friction of largest friction dissipation is 0.4-0.6 crushable, 0.6-0.8 uncrushable",
     "mu of the largest E_f at the end: crushable in 0.4-0.6, uncrushable in 0.6-0.8, crushable lower", claim11),
    ("at equal B_b, friction dissipation falls with mu",
     "E_f where each run first reaches the largest B_b all runs reach falls strictly", claim12),
]


# ---- report sections -------------------------------------------------------------------------

def sh(*cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def machine():
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "unknown")
    mem = next((l.split()[1] for l in open("/proc/meminfo") if l.startswith("MemTotal")), "0")
    return [f"- machine: `{sh('uname', '-a')}`", f"- CPU: {cpu}, {os.cpu_count()} cores, "
            f"{int(mem) / 2**20:.1f} GiB memory", f"- commit: `{sh('git', '-C', REPO, 'rev-parse', '--short', 'HEAD')}` "
            "(the repository when this report was made; each run's binary is in the run table's commit column)",
            f"- load average when this report was made: {open('/proc/loadavg').read().split()[0]} "
            "(the run times below are wall-clock and grow when runs share the cores)"]


def agglomerates(scene):
    return ((load_scene(scene) or {}).get("specimen") or {}).get("agglomerates")


def sweep_label(scene, stress):
    n, paper = agglomerates(scene), agglomerates(PAPER_SCENE)
    size = "full specimen" if n == paper else f"small specimen ({n} agglomerates), not the paper's {paper}"
    return f"{stress / 1e3:g} kPa, {size} (`{scene}`)"


def sweeps(runs):
    """{(scene, stress): (crushable runs by mu, uncrushable runs by mu)} of completed runs;
    a friction present twice keeps the matrix-named folder."""
    out = {}
    for r in sorted(runs, key=lambda r: (SMALL_RE.match(r.name) is not None, r.name)):
        if not r.completed:
            continue
        group = out.setdefault((r.scene, r.stress), ({}, {}))[0 if r.crushable else 1]
        group.setdefault(r.mu, r)
    return {k: ([c[m] for m in sorted(c)], [u[m] for m in sorted(u)]) for k, (c, u) in out.items()}


def figures(crush, unc, fig_dir):
    if not crush:
        return [], "no crushable run in this sweep"
    label = lambda g: ",".join(rf"$\mu$ = {r.mu:g}" for r in g)
    cmd = [sys.executable, os.path.join(REPO, "viz", "figures.py"), *[r.folder for r in crush], "--out", fig_dir,
           "--labels", label(crush)]
    if unc:
        cmd += ["--uncrushable", *[r.folder for r in unc], "--uncrushable-labels", label(unc)]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode:
        print(res.stderr, file=sys.stderr)
    return [l for l in res.stdout.splitlines() if l.endswith(".png")], res.stderr.strip()


def prepared_states(runs_dir):
    """File hash -> state hash of every preparation in runs_dir: prep_*/summary.json and the
    summaries of earlier preparations of the same folder it keeps (summary.<hash>.json)."""
    states = {}
    for name in sorted(os.listdir(runs_dir)) if os.path.isdir(runs_dir) else []:
        folder = os.path.join(runs_dir, name)
        if not (name.startswith("prep_") and os.path.isdir(folder)):
            continue
        for f in sorted(os.listdir(folder)):
            if re.fullmatch(r"summary(\.[0-9a-f]{16})?\.json", f):
                with open(os.path.join(folder, f)) as g:
                    s = json.load(g)
                if (s.get("prepared") or {}).get("hash") and s.get("state_hash"):
                    states[s["prepared"]["hash"]] = s["state_hash"]
    return states


def prepared_state(run, states):
    """The state hash of the prepared state a run was sheared from, '-' for none, or the file
    hash with '(file)' when no summary here gives its state."""
    origin = (run.summary or {}).get("prepared_from")
    if not origin:
        return "-"
    return origin.get("prepared_state_hash") or states.get(origin.get("hash")) or f"{origin.get('hash')} (file)"


def run_times(runs):
    states = prepared_states(os.path.dirname(runs[0].folder)) if runs else {}
    lines = ["| run | commit | prepared state | status | balls | bonds | dt (s) | isotropic: steps, s | "
             "shear: steps, s | stages (s) | steps/s |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        s = r.summary
        if s:
            st = {x["name"]: f"{x['steps']}, {x['seconds']:.0f}" for x in s["stages"]}
            sec = stage_seconds(s)
            lines.append(f"| {r.name} | {s.get('crumble_commit', '-')} | {prepared_state(r, states)} | {s['status']} | "
                         f"{s['balls']} | {s['bonds']} | "
                         f"{s['dt']:.4g} | {st.get('isotropic', '-')} | {st.get('shear', '-')} | {sec:.0f} | "
                         f"{s['steps'] / sec:.0f} |")
        else:
            stage, rates = r.log_rates()
            rate = f"{statistics.median(rates[-10:]):.0f} (log)" if rates else "-"
            lines.append(f"| {r.name} | - | {prepared_state(r, states)} | running or stopped: {r.stages[-1]} stage, "
                         f"step {r.all['step'][-1]:.0f} | - | "
                         f"{r.all['bonds_intact'][0]:.0f} | {r.all['time'][-1] / r.all['step'][-1]:.4g} | - | - | - | {rate} |")
    return lines


def shear_steps(spec, dt, eps_iso):
    """Steps of the triaxial stage: axial strain x H / (2 platens x velocity x dt), H the box
    height shortened by the isotropic axial strain."""
    tri = next(s for s in spec["stage"] if s.get("kind") == "triaxial")
    h = spec["specimen"]["box"][2] * (1.0 - eps_iso)
    return tri["axial_strain"] * h / (2.0 * tri["platen_velocity"] * dt)


def breaks_logged(run):
    path = os.path.join(run.folder, "breaks.csv")
    return sum(1 for _ in open(path)) - 1 if os.path.isfile(path) else 0


def case_time(scene, runs):
    """(seconds per case or None, how it was found, in-progress lines) for one scene."""
    done = [r for r in runs if r.completed and r.scene == scene]
    if done:
        sec = statistics.mean(stage_seconds(r.summary) for r in done)
        return sec, f"mean wall time of the stages of {len(done)} completed run(s) of this scene", []
    notes, best = [], None
    for r in runs:
        if r.completed or r.scene != scene:
            continue
        stage, rates = r.log_rates()
        if not rates:
            continue
        rate = statistics.median(rates[-10:])
        dt = r.all["time"][-1] / r.all["step"][-1]
        iso = [i for i, s in enumerate(r.stages) if s == "isotropic"]
        eps_iso = r.all["axial_strain"][iso[-1]] if iso else 0.0
        n_shear = shear_steps(r.spec, dt, eps_iso)
        iso_steps = r.all["step"][iso[-1]] + 1 if iso else 0
        row = r.all
        target = next(s for s in r.spec["stage"] if s.get("kind") == "isotropic")["confining_stress"]
        notes.append(f"`{r.name}` ({r.scene}, log `{os.path.basename(r.log)}`): {stage} stage, step "
                     f"{row['step'][-1]:.0f} (simulated {1e3 * row['time'][-1]:.3g} ms, dt {dt:.4g} s), "
                     f"{rate:.0f} steps/s (median of the log's last lines); p = {kpa(row['p'][-1])} against the "
                     f"target {kpa(target)}, eps_a {pct(row['axial_strain'][-1])}, eps_v {pct(row['volumetric_strain'][-1])}, "
                     f"B_b of this stage {pct(row['bond_broken_ratio'][-1])} ({breaks_logged(r)} breaks in breaks.csv), "
                     f"{row['fragments'][-1]:.0f} fragments. Shearing to the "
                     f"scene's end would take {n_shear:.3g} steps = {n_shear / rate / 3600:.1f} h at this rate.")
        if stage == "isotropic":
            notes[-1] += (f" The isotropic stage has not converged after {iso_steps:.0f} steps "
                          f"({iso_steps / rate / 3600:.1f} h), so a case takes at least "
                          f"{(n_shear + iso_steps) / rate / 3600:.1f} h.")
        sec = (n_shear + iso_steps) / rate
        best = sec if best is None else max(best, sec)
    if best is None:
        return None, "no run of this scene has progressed", notes
    return best, "lower bound from the running case(s): isotropic steps so far + shear steps, at the logged rate", notes


def not_measured(runs, scenes):
    lines = []
    for scene in scenes:
        have = {(r.stress, r.mu, r.crushable) for r in runs if r.completed and r.scene == scene}
        want = [(s, m, True) for s in MATRIX_STRESSES for m in MATRIX_FRICTIONS]
        want += [(MATRIX_STRESSES[0], m, False) for m in MATRIX_FRICTIONS]
        missing = [w for w in want if w not in have]
        sec, how, notes = case_time(scene, runs)
        lines.append(f"### {sweep_label(scene, MATRIX_STRESSES[0]).split(', ', 1)[1]}\n")
        if not missing:
            lines.append("Every case of the matrix is complete.\n")
            continue
        names = ", ".join(f"s{s / 1e3:g}e3_mu{m:g}" + ("" if c else "_uncrushable") for s, m, c in missing)
        lines.append(f"{len(missing)} of {len(want)} cases missing from this folder: {names}.\n")
        if sec is None:
            lines.append(f"Time per case: unknown ({how}).\n")
        else:
            lines.append(f"Time per case: about {sec / 3600:.2g} h ({how}); all {len(missing)} with "
                         f"`--jobs {os.cpu_count()}` on this machine: about {len(missing) * sec / os.cpu_count() / 3600:.2g} h "
                         f"(`validation/run_matrix.sh --scene {scene}`). Other stresses may need more isotropic steps.\n")
        lines += [f"- {n}" for n in notes] + [""]
    return lines


def claims_table(crush, unc):
    rows = ["| # | the paper's claim | criterion | measured | verdict | note |", "|---|---|---|---|---|---|"]
    verdicts = []
    for k, (claim, criterion, fn) in enumerate(CLAIMS, start=1):
        if len(crush) < 2:
            measured, v, note = "fewer than two frictions", "not measured", ""
        else:
            measured, v, note = fn(crush, unc)
        verdicts.append(v)
        rows.append(f"| {k} | {claim} | {criterion} | {measured} | **{v}** | {note} |")
    return rows, verdicts


METHOD = """\
- Only the rows of the `shear` stage are used; crumble restarts strains, energies and breakage at
  zero when shearing starts. Strains are compression positive (eps_v < 0 is dilation).
- q and q/p fluctuate from row to row (a few hundred contacts carry the load); their peaks and
  end values are those of a running mean over +-{smooth} axial strain. Everything else uses the
  rows as written.
- "Rises with mu" means strictly increasing from each friction to the next; "falls" likewise.
- B_r is the `breakage_index` column (paper Eq. 2 as printed, linear in D); Hardin's log-D form
  (`breakage_index_hardin`) is listed for comparison.
- PSD (claim 8): passing F(D) of the first and last `psd.csv` snapshot as step functions, the
  rise F_last(D) - F_first(1.01 D) on 2000 log-spaced sizes (the 1% lets an agglomerate that only
  shortened elastically between the snapshots count as unchanged: without it such a fragment
  makes a spike of its whole mass: the first two runs showed such spikes, e.g. at 4.2 mm, which
  is why the allowance was added); reported: the size of the largest rise and the band where
  the rise is at least half of it. "New fragments" are those of the last snapshot finer than
  0.99 x the smallest initial size.
- Energies (claims 9-12): E_f = `E_friction`, E_w = `E_boundary`, stored terms = `dE_strain`,
  `dE_bond`, `dE_kinetic` (changes since the start of shearing; `E_strain`, `E_bond`, `E_kinetic` in files of earlier builds), the paper's E_d = `E_damping` +
  `E_bond_released` + `E_contact_released` + `energy_residual`.
- Claim 12: E_f where B_b first reaches the level, linear between the two rows around it.
"""


def included(title, path, rel):
    """Section TITLE holding the README at path without its title line: its headings one level
    down, its relative links and images pointed at the same files from the report (rel)."""
    with open(path) as f:
        lines = f.read().rstrip().split("\n")
    if lines and lines[0].startswith("# "):
        lines = lines[1:]
    here = os.path.dirname(os.path.abspath(path))
    link = re.compile(r"(\]\()([^)\s:#]+)(\))")
    out = [f"## {title}\n", f"From [{rel(path)}]({rel(path)}).", ""]
    for line in lines:
        if line.startswith("#"):
            line = "#" + line
        out.append(link.sub(lambda m: m[1] + rel(os.path.join(here, m[2])) + m[3], line))
    return out + [""]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("runs_dir")
    p.add_argument("--out", default=os.path.join(REPO, "validation", "REPORT.md"))
    p.add_argument("--figures-dir", default=os.path.join(REPO, "validation", "figures"))
    p.add_argument("--scene-of", action="append", default=[], metavar="RUN=SCENE")
    p.add_argument("--include", action="append", default=[], metavar="TITLE=README")
    a = p.parse_args(argv)
    for x in a.include:
        if "=" not in x or not os.path.isfile(x.split("=", 1)[1]):
            p.error(f"--include takes TITLE=README with README an existing file, got '{x}'")
    scene_of = dict(x.split("=", 1) for x in a.scene_of)
    runs = find_runs(a.runs_dir, scene_of)
    if not runs:
        p.error(f"no run folder (with history.csv) in {a.runs_dir}")
    here = os.path.dirname(os.path.abspath(a.out))
    rel = lambda path: os.path.relpath(path, here)
    groups = sweeps(runs)
    out = ["# crumble validation: the paper's claims, measured\n",
           f"Generated by `validation/report.py {a.runs_dir}` on "
           f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC. Every number below is computed by "
           "the script from the runs' `history.csv`, `psd.csv`, `summary.json` and logs; none is typed in. "
           "Each claim's criterion is stated next to it and in Method; none is tuned to pass (the one change made "
           "after looking at runs, claim 8's allowance for elastic shortening, is explained in Method).\n",
           "## Machine and commit\n", *machine(), ""]
    summary = ["## Summary\n", "| # | claim | " + " | ".join(sweep_label(*k) for k in groups) + " |",
               "|---|---|" + "---|" * len(groups)]
    body, verdicts = [], []
    for (scene, stress), (crush, unc) in groups.items():
        slug = f"{os.path.splitext(os.path.basename(scene))[0]}_{stress / 1e3:g}kPa"
        pngs, err = figures(crush, unc, os.path.join(a.figures_dir, slug))
        body += [f"## {sweep_label(scene, stress)}\n",
                 f"Crushable: {', '.join(f'`{r.name}`' for r in crush)}; uncrushable: "
                 f"{', '.join(f'`{r.name}`' for r in unc) or 'none'}.\n"]
        iso = [r.stage("isotropic") for r in crush + unc if r.stage("isotropic")]
        checks = [f"{r.name} {kpa(st['final']['p'])}" for r, st in zip(crush + unc, iso)]
        same = all(st["final"] == iso[0]["final"] and st["steps"] == iso[0]["steps"] for st in iso)
        body.append(f"Mean stress p at the end of the isotropic stage (target {kpa(stress)}): {'; '.join(checks)}. "
                    f"The isotropic stage's step count and final values (summary.json) are "
                    + ("identical in every run: all shear from the same isotropic state.\n" if same else
                       "NOT identical across the runs: they do not shear from one isotropic state.\n"))
        rows, v = claims_table(crush, unc)
        verdicts.append(v)
        body += ["### Claims\n", *rows, "", "### Figures\n"]
        body += [f"![{os.path.basename(f)}]({rel(f)})\n" for f in pngs] or [f"No figure written: {err}\n"]
    for k, (claim, _, _) in enumerate(CLAIMS):
        summary.append(f"| {k + 1} | {claim} | " + " | ".join(v[k] for v in verdicts) + " |")
    out += summary + ["", "## Runs and run times\n",
                      "Wall-clock seconds from `summary.json`; runs made while other processes shared the CPU are "
                      "slower than alone.\n", *run_times(runs), ""]
    for x in a.include:
        body += included(*x.split("=", 1), rel)
    out += body + ["## Method\n", METHOD.format(smooth=pct(SMOOTH)), "## Analytic cases\n",
                   f"The analytic validation cases (contacts, integration, energy, the parallel bond, the "
                   f"cantilever, the protocol) and their tables: [validation/README.md]"
                   f"({rel(os.path.join(REPO, 'validation', 'README.md'))}).\n",
                   "## What is not yet measured\n",
                   "The paper's matrix: frictions " + ", ".join(f"{m:g}" for m in MATRIX_FRICTIONS) + " at "
                   + ", ".join(f"{s / 1e3:g}" for s in MATRIX_STRESSES) + " kPa, and the uncrushable specimens at "
                   f"{MATRIX_STRESSES[0] / 1e3:g} kPa (Fig. 8b).\n"]
    # The scenes this folder holds runs of (the paper's first), or the paper's when it holds none:
    # a folder of small-specimen runs says what is missing of its own matrix, not the paper's.
    scenes = sorted(sorted({r.scene for r in runs if r.scene}), key=lambda x: x != PAPER_SCENE) or [PAPER_SCENE]
    out += not_measured(runs, scenes)
    unknown = [r.name for r in runs if not r.scene]
    if unknown:
        out.append("Runs of unknown scene (pass --scene-of): " + ", ".join(unknown) + "\n")
    with open(a.out, "w") as f:
        f.write("\n".join(out).rstrip() + "\n")
    print(a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
