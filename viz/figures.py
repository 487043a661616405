#!/usr/bin/python3
"""Plots of the paper's Figs. 3-9 from crumble run folders (history.csv, psd.csv).

    viz/figures.py RUN_DIR [RUN_DIR ...] --out OUT_DIR [--labels mu=0.2,mu=0.4,...]
                   [--uncrushable RUN_DIR ...] [--uncrushable-labels ...] [--stage shear]

One curve per run (e.g. a friction sweep). Only rows of one stage are plotted (default "shear";
if no row has that name, the last stage in history.csv). Strains and energies in history.csv
restart at 0 at each stage start, so the stage rows are plotted as they are.
Units on the plots: strains in %, stresses in kPa (history.csv holds Pa), sizes in mm (psd.csv
holds m), energies in J or mJ/uJ (one unit per figure, chosen from the largest value).
Run with Debian's /usr/bin/python3 (it sees python3-matplotlib and python3-numpy).
"""
import argparse
import gzip
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # off-screen backend: no display needed
import matplotlib.pyplot as plt  # noqa: E402  (must follow matplotlib.use)
import numpy as np  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter  # noqa: E402

DPI = 120
plt.rcParams.update({"font.size": 11, "axes.labelsize": 12, "axes.titlesize": 12,
                     "legend.fontsize": 10, "lines.linewidth": 1.8, "axes.grid": True,
                     "grid.alpha": 0.3})

# Energy terms of Fig. 7 (paper Eq. 4 symbols): (label, history.csv columns summed, colour).
# dE_strain, dE_bond and dE_kinetic in history.csv are changes since the stage start.
ENERGY_TERMS = [
    (r"$E_w$ boundary work (input)", ("E_boundary",), "black"),
    (r"$\Delta E_c$ contact strain", ("dE_strain",), "tab:blue"),
    (r"$\Delta E_{pb}$ bond strain", ("dE_bond",), "tab:orange"),
    (r"$E_f$ friction", ("E_friction",), "tab:red"),
    (r"$\Delta E_k$ kinetic", ("dE_kinetic",), "tab:purple"),
    (r"$E_{damp}$ local damping", ("E_damping",), "tab:green"),
    (r"$E_{rel}$ released (bonds + contacts)", ("E_bond_released", "E_contact_released"),
     "tab:brown"),
    ("residual of Eq. 4", ("energy_residual",), "tab:gray"),
]
BODY_TERM = (r"$E_b$ body work (gravity)", ("E_body",), "tab:olive")
# Contact dashpots: drawn when a run has them (files of earlier builds have no such column).
VISCOUS_TERM = (r"$E_{visc}$ contact dashpots", ("E_viscous",), "tab:cyan")


class RunError(Exception):
    """A run folder that cannot be plotted at all (the message names the folder)."""


class Run:
    """One run folder: its label, colour, the chosen stage's history columns and its PSD."""

    def __init__(self, folder, label, stage, cols, psd):
        self.folder = folder
        self.label = label
        self.stage = stage      # name of the stage whose rows are in cols
        self.cols = cols        # column name -> numpy array (float) of the stage rows
        self.psd = psd          # list of (strain, D [m], passing [0..1]) or None
        self.colour = None

    def eps_a(self):
        """Axial strain in %."""
        return 100.0 * self.cols["axial_strain"]


def warn(msg):
    print(f"figures.py: {msg}", file=sys.stderr)


def open_text(path):
    """A text file, or its gzip-compressed form (committed results keep history.csv.gz)."""
    return gzip.open(path, "rt", newline="") if path.endswith(".gz") else open(path, newline="")


EARLIER_NAMES = {"E_strain": "dE_strain", "E_bond": "dE_bond", "E_kinetic": "dE_kinetic"}


def read_history(path):
    """history.csv (or history.csv.gz) -> (stage names per row, {column: list of float})."""
    with open_text(path) as f:
        rows = list(csv.reader(f))
    if not rows:
        raise RunError(f"{path} is empty (no header)")
    # Earlier builds named the stored terms' changes E_strain, E_bond, E_kinetic.
    header = [EARLIER_NAMES.get(name, name) for name in rows[0]]
    if "stage" not in header or "axial_strain" not in header:
        raise RunError(f"{path}: header has no 'stage' or 'axial_strain' column")
    stages, cols = [], {name: [] for name in header if name != "stage"}
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise RunError(f"{path}:{line}: {len(row)} fields, header has {len(header)}")
        for name, value in zip(header, row):
            if name == "stage":
                stages.append(value)
            else:
                try:  # an empty field: a quantity that does not apply (or the ledger off)
                    cols[name].append(float(value) if value != "" else float("nan"))
                except ValueError:
                    raise RunError(f"{path}:{line}: column {name}: '{value}' is not a number")
    return stages, cols


def select_stage(stages, wanted):
    """Name of the stage to plot: `wanted` if any row has it, else the last stage present."""
    if wanted in stages:
        return wanted
    return stages[-1]


def read_psd(path):
    """psd.csv (columns strain, D, passing in any order) -> [(strain, D, passing)] by strain."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = {"strain", "D", "passing"} - set(reader.fieldnames or [])
        if missing:
            raise ValueError(f"{path}: missing column(s) {', '.join(sorted(missing))}")
        blocks = {}
        for row in reader:
            try:
                point = (float(row["D"]), float(row["passing"]))
                blocks.setdefault(float(row["strain"]), []).append(point)
            except (TypeError, ValueError):  # TypeError: a short row gives None fields
                raise ValueError(f"{path}:{reader.line_num}: not a row of numbers: {row}")
    out = []
    for strain in sorted(blocks):
        pts = sorted(blocks[strain])  # D ascending (crumble writes it so; sorting costs nothing)
        out.append((strain, np.array([p[0] for p in pts]), np.array([p[1] for p in pts])))
    return out


def friction_label(folder, stage):
    """'mu = 0.4' if summary.json records the stage's friction (the stage entry's "friction"
    or "mu", else a top-level one), otherwise None."""
    try:
        with open(os.path.join(folder, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        return None
    places = [s for s in summary.get("stages", []) if s.get("name") == stage] + [summary]
    for place in places:
        for key in ("friction", "mu"):
            if isinstance(place.get(key), (int, float)):
                return rf"$\mu$ = {place[key]:g}"
    return None


def load_run(folder, label, wanted_stage):
    if not os.path.isdir(folder):
        raise RunError(f"run folder '{folder}' does not exist")
    hist = os.path.join(folder, "history.csv")
    if not os.path.isfile(hist) and os.path.isfile(hist + ".gz"):
        hist += ".gz"
    if not os.path.isfile(hist):
        raise RunError(f"run folder '{folder}' has no history.csv")
    stages, cols = read_history(hist)
    if not stages:
        raise RunError(f"{hist} has a header but no data rows")
    stage = select_stage(stages, wanted_stage)
    if stage != wanted_stage:
        warn(f"{hist}: no row of stage '{wanted_stage}', plotting the last stage '{stage}'")
    mask = np.array([s == stage for s in stages])
    cols = {name: np.array(v)[mask] for name, v in cols.items()}
    psd = None
    psd_path = os.path.join(folder, "psd.csv")
    try:
        psd = read_psd(psd_path) or None
        if psd is None:
            warn(f"{psd_path} has no snapshot rows")
    except OSError:
        warn(f"run folder '{folder}' has no psd.csv")
    except ValueError as e:
        warn(str(e))
    name = os.path.basename(os.path.normpath(folder))
    return Run(folder, label or friction_label(folder, stage) or name, stage, cols, psd)


def have_columns(runs, columns, figure):
    """True if every run has the columns; else say which are missing (figure is skipped)."""
    ok = True
    for run in runs:
        missing = [c for c in columns if c not in run.cols]
        if missing:
            warn(f"skipping {figure}: {run.folder}/history.csv lacks {', '.join(missing)}")
            ok = False
    return ok


def energy_unit(arrays):
    """(scale, unit) so that the largest |E| reads between 1 and 1000 in that unit."""
    top = max((float(np.max(np.abs(a))) for a in arrays if a.size), default=0.0)
    for scale, unit in ((1.0, "J"), (1e3, "mJ"), (1e6, r"$\mu$J")):
        if top >= 1.0 / scale:
            return scale, unit
    return 1e6, r"$\mu$J"


def term_value(run, columns):
    return sum(run.cols[c] for c in columns)


def panel_grid(n, width, **share):
    """A figure of n panels (inches width x 4.8 each), two per row; unused slots hidden.
    Returns (figure, the n axes in reading order)."""
    ncols = min(n, 2)
    nrows = math.ceil(n / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(width * ncols, 4.8 * nrows), squeeze=False,
                             layout="constrained", **share)
    for a in axes.flat[n:]:
        a.set_visible(False)
    return fig, list(axes.flat[:n])


def save(fig, out_dir, name):
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return path


def fig3(runs, unc, out_dir):
    if not have_columns(runs, ["q", "volumetric_strain", "stress_ratio"], "fig3"):
        return None
    fig, ax = plt.subplots(1, 3, figsize=(16, 4.8), layout="constrained")
    for run in runs:
        kw = dict(color=run.colour, label=run.label)
        ax[0].plot(run.eps_a(), run.cols["q"] / 1e3, **kw)
        ax[1].plot(run.eps_a(), 100.0 * run.cols["volumetric_strain"], **kw)
        ax[2].plot(run.eps_a(), run.cols["stress_ratio"], **kw)
    ax[1].axhline(0.0, color="black", lw=0.8)
    ylabels = [r"deviatoric stress $q = \sigma_1 - \sigma_3$ (kPa)",
               "volumetric strain $\\varepsilon_v$ (%)\n(compression +, dilation \u2212)",
               r"stress ratio $q/p$ (-)"]
    for a, yl, tag in zip(ax, ylabels, "abc"):
        a.set_xlabel(r"axial strain $\varepsilon_a$ (%)")
        a.set_ylabel(yl)
        a.set_title(f"({tag})")
        a.legend()
    fig.suptitle("Fig. 3  Stress-strain-volume behaviour")
    return save(fig, out_dir, "fig3_stress_strain.png")


def fig4(runs, unc, out_dir):
    with_psd = [r for r in runs if r.psd]
    if not with_psd:
        warn("skipping fig4: no run has a usable psd.csv")
        return None
    fig, axes = panel_grid(len(with_psd), 6.4, sharex=True, sharey=True)
    for a, run in zip(axes, with_psd):
        colours = plt.cm.viridis(np.linspace(0.0, 0.85, len(run.psd)))
        widths = np.linspace(3.0, 1.4, len(run.psd))  # later curves thinner: an unchanged
        for (strain, D, passing), c, w in zip(run.psd, colours, widths):  # PSD stays visible
            # steps-post: F(D) of a discrete set of fragments is a step function of D.
            a.plot(1e3 * D, 100.0 * passing, drawstyle="steps-post", color=c, lw=w,
                   label=rf"$\varepsilon_a$ = {100.0 * strain:g} %")
        a.set_xscale("log")
        # Plain-number tick labels at 1-2-5 steps: the sizes span only ~1.5 decades, where
        # matplotlib's default log labels (10^0 only) give no readable scale.
        a.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        a.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:g}"))
        a.xaxis.set_minor_formatter(NullFormatter())
        a.set_xlabel("fragment size D (mm)")
        a.set_ylabel("mass passing (%)")
        a.set_title(run.label)
        a.legend(loc="upper left")
    fig.suptitle("Fig. 4  Evolution of the particle size distribution")
    return save(fig, out_dir, "fig4_psd.png")


def curves(runs, xcol, ycol, xscale, yscale, xlabel, ylabel, title, name, out_dir):
    """One panel, one curve per run: y = yscale * ycol against x = xscale * xcol."""
    if not have_columns(runs, [xcol, ycol], name):
        return None
    fig, a = plt.subplots(figsize=(6.4, 4.8), layout="constrained")
    for run in runs:
        a.plot(xscale * run.cols[xcol], yscale * run.cols[ycol], color=run.colour,
               label=run.label)
    a.set_xlabel(xlabel)
    a.set_ylabel(ylabel)
    a.legend()
    a.set_title(title)
    return save(fig, out_dir, name)


def fig5(runs, unc, out_dir):
    return curves(runs, "axial_strain", "bond_broken_ratio", 100.0, 100.0,
                  r"axial strain $\varepsilon_a$ (%)",
                  r"bond broken ratio $B_b = N_b / N_p$ (%)",
                  "Fig. 5  Bond broken ratio (Eq. 1)", "fig5_bond_broken_ratio.png", out_dir)


def fig6(runs, unc, out_dir):
    if not have_columns(runs, ["breakage_index", "breakage_index_hardin"], "fig6"):
        return None
    fig, a = plt.subplots(figsize=(6.4, 4.8), layout="constrained")
    for run in runs:
        a.plot(run.eps_a(), 100.0 * run.cols["breakage_index"], color=run.colour,
               label=run.label)
        a.plot(run.eps_a(), 100.0 * run.cols["breakage_index_hardin"], color=run.colour,
               ls="--")
    # One legend: the runs' colours (their solid lines), then the two line styles in grey.
    styles = [plt.Line2D([], [], color="dimgray", ls="-", label="Eq. 2 (linear D)"),
              plt.Line2D([], [], color="dimgray", ls="--", label="Hardin (log D)")]
    a.legend(handles=a.get_lines()[::2] + styles, loc="best")
    a.set_xlabel(r"axial strain $\varepsilon_a$ (%)")
    a.set_ylabel(r"relative breakage index $B_r$ (%)")
    a.set_title("Fig. 6  Relative breakage index")
    return save(fig, out_dir, "fig6_breakage_index.png")


def fig7(runs, unc, out_dir):
    cols = sorted({c for _, cs, _ in ENERGY_TERMS + [BODY_TERM] for c in cs})
    if not have_columns(runs, cols, "fig7"):
        return None
    # Gravity is off in the paper; E_b is drawn only when some run has body work.
    terms = ENERGY_TERMS[:1] + ([BODY_TERM] if any(np.any(r.cols["E_body"] != 0) for r in runs)
                               else []) + ENERGY_TERMS[1:]
    if all("E_viscous" in r.cols for r in runs) and any(np.any(r.cols["E_viscous"] != 0) for r in runs):
        terms.insert(terms.index(ENERGY_TERMS[5]) + 1, VISCOUS_TERM)
    scale, unit = energy_unit([term_value(r, cs) for r in runs for _, cs, _ in terms])
    fig, axes = panel_grid(len(runs), 6.8, sharey=True)
    for a, run in zip(axes, runs):
        for label, cs, colour in terms:
            a.plot(run.eps_a(), scale * term_value(run, cs), color=colour, label=label,
                   ls=":" if cs == ("energy_residual",) else "-")
        a.set_xlabel(r"axial strain $\varepsilon_a$ (%)")
        a.set_ylabel(f"energy ({unit})")
        a.set_title(run.label)
    axes[0].legend(loc="upper left", fontsize=9)
    fig.suptitle("Fig. 7  Energy terms of Eq. 4 (changes since the start of the stage)")
    return save(fig, out_dir, "fig7_energy.png")


def fig8(runs, unc, out_dir):
    groups = [("(a) crushable", runs)] + ([("(b) uncrushable", unc)] if unc else [])
    if not have_columns(runs + unc, ["E_friction"], "fig8"):
        return None
    scale, unit = energy_unit([r.cols["E_friction"] for _, g in groups for r in g])
    fig, axes = plt.subplots(1, len(groups), figsize=(6.4 * len(groups), 4.8), squeeze=False,
                             sharey=True, layout="constrained")
    for a, (title, group) in zip(axes.flat, groups):
        for run in group:
            a.plot(run.eps_a(), scale * run.cols["E_friction"], color=run.colour,
                   label=run.label)
        a.set_xlabel(r"axial strain $\varepsilon_a$ (%)")
        a.set_ylabel(f"friction dissipation $E_f$ ({unit})")
        a.set_title(title)
        a.legend()
    fig.suptitle("Fig. 8  Frictional dissipation")
    return save(fig, out_dir, "fig8_friction_dissipation.png")


def fig9(runs, unc, out_dir):
    if not have_columns(runs, ["E_friction"], "fig9"):
        return None
    scale, unit = energy_unit([r.cols["E_friction"] for r in runs])
    return curves(runs, "bond_broken_ratio", "E_friction", 100.0, scale,
                  r"bond broken ratio $B_b$ (%)", f"friction dissipation $E_f$ ({unit})",
                  "Fig. 9  Frictional dissipation against bond broken ratio",
                  "fig9_friction_vs_Bb.png", out_dir)


FIGURES = [fig3, fig4, fig5, fig6, fig7, fig8, fig9]


def split_labels(text, count, option, parser):
    if text is None:
        return [None] * count
    labels = text.split(",")
    if len(labels) != count:
        parser.error(f"{option} has {len(labels)} labels for {count} run folders")
    return labels


def main(argv=None):
    p = argparse.ArgumentParser(description="Plot the paper's Figs. 3-9 from crumble runs.")
    p.add_argument("runs", nargs="+", metavar="RUN_DIR", help="crumble output folders")
    p.add_argument("--out", required=True, metavar="OUT_DIR", help="folder for the PNGs")
    p.add_argument("--labels", help="comma-separated legend labels, one per RUN_DIR")
    p.add_argument("--uncrushable", nargs="+", default=[], metavar="RUN_DIR",
                   help="runs with unbreakable bonds (Fig. 8b)")
    p.add_argument("--uncrushable-labels", help="comma-separated labels for --uncrushable")
    p.add_argument("--stage", default="shear", help="stage to plot (default: shear)")
    args = p.parse_args(argv)
    labels = split_labels(args.labels, len(args.runs), "--labels", p)
    unc_labels = split_labels(args.uncrushable_labels, len(args.uncrushable),
                              "--uncrushable-labels", p)
    try:
        runs = [load_run(d, lab, args.stage) for d, lab in zip(args.runs, labels)]
        unc = [load_run(d, lab, args.stage) for d, lab in zip(args.uncrushable, unc_labels)]
    except (RunError, OSError) as e:
        warn(str(e))
        return 1
    # One colour per label, so a friction value has the same colour in Fig. 8 (a) and (b).
    palette = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    colours = {}
    for run in runs + unc:
        run.colour = colours.setdefault(run.label, palette[len(colours) % len(palette)])
    os.makedirs(args.out, exist_ok=True)
    written = [path for make in FIGURES if (path := make(runs, unc, args.out))]
    if not written:
        warn("no figure written")
        return 1
    print("\n".join(written))
    return 0


if __name__ == "__main__":
    sys.exit(main())
