#!/usr/bin/python3
"""The measured spread behind the bands of the oracle's cases whose reference is crumble's own
run (docs/ORACLE.md): crush_agglomerate (the default) and triaxial_small.

Exports the case, runs it as exported (the reference), then RUNS copies whose ball positions
are each moved by up to SIZE (1e-9) of the ball's radius along every axis (seeded, one seed per
copy: the chaotic floor), then the protocol's latitude: for crush_agglomerate the platens at
0.9 and 1.1 times their speed over the same closure (the rate sensitivity), for triaxial_small
the time step at 0.8 times and the servo gain at half (what another code may choose
otherwise). It prints every run's judged quantities and, per quantity, the largest deviation
from the reference of each group. Exits 1 when a run falls outside the case's bands (they no
longer cover the spread: measure again and widen them) or when the perturbed runs all match
the reference exactly (the perturbation did not take).

For triaxial_small it measures the spread of one specimen's run, seed_1's (the case judges the
means over eight specimens because this spread is large); each run is judged against the bands
of those means, which a single run may well leave (then it exits 1 after the table).

Usage: oracle_spread.py CRUMBLE WORKDIR [--case CASE] [--runs N] [--size SIZE]
       (crush_agglomerate, 16 runs, 1e-9 by default)
"""
import argparse
import random
import re
import subprocess
import sys
from pathlib import Path

LINE = re.compile(r"^(\S+)\s+expected \S+\s+observed (\S+)")


def run(crumble, case, folder, sets=()):
    """Runs folder/scene.toml into folder/out; returns the judged values by name and whether
    every one is within its band. triaxial_small is judged on the means over its eight
    specimens: one run is judged as eight copies of itself (folder_judge/seed_N links to it)."""
    args = [crumble, "run", "scene.toml", "--out", "out"]
    for s in sets:
        args += ["--set", s]
    done = subprocess.run(args, cwd=folder, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"error: crumble run in {folder} failed: {done.stderr.strip()}")
    judge_dir = folder
    if case == "triaxial_small":
        judge_dir = folder.parent / (folder.name + "_judge")
        judge_dir.mkdir(exist_ok=True)
        for k in range(1, 9):
            link = judge_dir / f"seed_{k}"
            if not link.is_symlink():
                link.symlink_to(folder.resolve())
    judged = subprocess.run([crumble, "oracle", "judge", case, str(judge_dir)], capture_output=True, text=True)
    if judged.returncode == 2:
        sys.exit(f"error: crumble oracle judge in {folder} refused: {judged.stderr.strip()}")
    values = {}
    for line in judged.stdout.splitlines():
        m = LINE.match(line)
        if m:
            values[m.group(1)] = float(m.group(2))
    return values, judged.returncode == 0


def moved(rng, x, radius, size):
    return [v + rng.uniform(-1.0, 1.0) * size * radius for v in x]


def perturbed_scene(files, seed, size):
    """The case's files with every [[ball]] position of scene.toml moved by u r size per axis,
    u uniform in [-1, 1]."""
    rng = random.Random(seed)
    lines = files["scene.toml"].split("\n")
    for k, line in enumerate(lines):
        if not line.startswith("position = ["):
            continue
        radius = float(lines[k + 1].split("=")[1])
        x = moved(rng, [float(v) for v in line[len("position = ["):-1].split(",")], radius, size)
        lines[k] = "position = [" + ", ".join(repr(v) for v in x) + "]"
    return dict(files, **{"scene.toml": "\n".join(lines)})


def perturbed_balls(files, seed, size):
    """The case's files with every ball of balls.csv (x, y, z, r, agg) moved likewise."""
    rng = random.Random(seed)
    lines = files["balls.csv"].rstrip("\n").split("\n")
    out = [lines[0]]
    for line in lines[1:]:
        x, y, z, r, agg = line.split(",")
        p = moved(rng, [float(x), float(y), float(z)], float(r), size)
        out.append(",".join(repr(v) for v in p) + f",{r},{agg}")
    return dict(files, **{"balls.csv": "\n".join(out) + "\n"})


def crush_protocol(files):
    scene = files["scene.toml"]
    speed = float(re.search(r'name = "top"\n(?:.*\n)*?velocity = \[0, 0, (\S+)\]', scene).group(1))
    steps = int(re.search(r"^steps = (\d+)", scene, re.M).group(1))
    return {f"speed x{f}": [f"wall.top.velocity=[0, 0, {speed * f!r}]", f"wall.bottom.velocity=[0, 0, {-speed * f!r}]",
                            f"stage.crush.steps={round(steps / f)}"] for f in (0.9, 1.1)}


def triaxial_protocol(files):
    dt = float(re.search(r"^dt = (\S+)", files["scene.toml"], re.M).group(1))
    return {"dt x0.8": [f"run.dt={dt * 0.8!r}"],
            "servo gain x0.5": ["stage.isotropic.servo_gain=0.25", "stage.shear.servo_gain=0.25"]}


CASES = {
    "crush_agglomerate": (perturbed_scene, crush_protocol, "src/oracle/crush_cases.cpp"),
    "triaxial_small": (perturbed_balls, triaxial_protocol, "src/oracle/triaxial_cases.cpp"),
}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("crumble")
    ap.add_argument("work")
    ap.add_argument("--case", choices=sorted(CASES), default="crush_agglomerate")
    ap.add_argument("--runs", type=int, default=16)
    ap.add_argument("--size", type=float, default=1e-9, help="the largest move per axis, in ball radii (1e-9)")
    a = ap.parse_args()
    perturb, protocol, source = CASES[a.case]
    a.crumble = str(Path(a.crumble).resolve())  # the runs start in the case folders
    work = Path(a.work)
    subprocess.run([a.crumble, "oracle", "export", a.case, str(work)], check=True, capture_output=True)
    ref_dir = work / a.case
    if a.case == "triaxial_small":
        ref_dir = ref_dir / "seed_1"  # the spread of one specimen's run
    files = {p.name: p.read_text() for p in ref_dir.iterdir() if p.is_file() and p.name != "expected.json"}
    ref, ok = run(a.crumble, a.case, ref_dir)
    outside = [] if ok else ["reference"]
    names = list(ref)
    print("run              " + " ".join(f"{n:>22}" for n in names))
    print("reference        " + " ".join(f"{ref[n]:>22.9g}" for n in names))
    groups = {"perturbed": [], "protocol": []}

    def one(group, label, folder_files, sets=()):
        d = work / label.replace(" ", "_")
        d.mkdir(parents=True, exist_ok=True)
        for name, text in folder_files.items():
            (d / name).write_text(text)
        v, ok = run(a.crumble, a.case, d, sets)
        outside.extend([] if ok else [d.name])
        groups[group].append(v)
        print(f"{label:<17}" + " ".join(f"{v[n]:>22.9g}" for n in names))

    for seed in range(1, a.runs + 1):
        one("perturbed", f"perturbed {seed}", perturb(files, seed, a.size))
    for label, sets in protocol(files).items():
        one("protocol", label, files, sets)
    for g, runs in groups.items():
        dev = [max(abs(v[n] - ref[n]) for v in runs) for n in names]
        print(f"{g + ' max|dev|':<17}" + " ".join(f"{x:>22.6g}" for x in dev))
        print(f"{g + ' rel.':<17}" + " ".join(f"{x / abs(ref[n]) if ref[n] else float('nan'):>22.3g}"
                                              for x, n in zip(dev, names)))
    if outside:
        sys.exit(f"error: outside the case's bands: {', '.join(outside)}; the bands no longer cover the spread: "
                 f"measure again with more runs and widen them ({source}, docs/ORACLE.md)")
    if all(v == ref for v in groups["perturbed"]):
        sys.exit("error: every perturbed run matches the reference exactly: the perturbation did not take")
    print("every run within the case's bands")


if __name__ == "__main__":
    main()
