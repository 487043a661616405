#!/usr/bin/python3
"""The measured spread behind the bands of the oracle's crush case (docs/ORACLE.md).

Exports crush_agglomerate, runs it as exported (the reference), then RUNS copies whose ball
positions are each moved by up to SIZE (1e-9) of the ball's radius along every axis (seeded,
one seed per copy: the chaotic floor), then the platens at 0.9 and 1.1 times their speed over the same
closure (the rate sensitivity), and prints every run's judged quantities and, per quantity,
the largest deviation from the reference of each group. Exits 1 when a run falls outside the
case's bands (they no longer cover the spread: measure again and widen them) or when the
perturbed runs all match the reference exactly (the perturbation did not take).

Usage: oracle_spread.py CRUMBLE WORKDIR [--runs N] [--size SIZE]   (16 runs, 1e-9 by default)
"""
import argparse
import random
import re
import subprocess
import sys
from pathlib import Path

CASE = "crush_agglomerate"
LINE = re.compile(r"^(\S+)\s+expected \S+\s+observed (\S+)")


def run(crumble, folder, sets=()):
    """Runs folder/scene.toml into folder/out; returns the judged values by name and whether
    every one is within its band."""
    args = [crumble, "run", "scene.toml", "--out", "out"]
    for s in sets:
        args += ["--set", s]
    done = subprocess.run(args, cwd=folder, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"error: crumble run in {folder} failed: {done.stderr.strip()}")
    judged = subprocess.run([crumble, "oracle", "judge", CASE, str(folder)], capture_output=True, text=True)
    if judged.returncode == 2:
        sys.exit(f"error: crumble oracle judge in {folder} refused: {judged.stderr.strip()}")
    values = {}
    for line in judged.stdout.splitlines():
        m = LINE.match(line)
        if m:
            values[m.group(1)] = float(m.group(2))
    return values, judged.returncode == 0


def perturbed(scene, seed, size):
    """The scene text with every ball position moved by u r size per axis, u uniform in [-1, 1]."""
    rng = random.Random(seed)
    lines = scene.split("\n")
    for k, line in enumerate(lines):
        if not line.startswith("position = ["):
            continue
        radius = float(lines[k + 1].split("=")[1])
        x = [float(v) for v in line[len("position = ["):-1].split(",")]
        x = [v + rng.uniform(-1.0, 1.0) * size * radius for v in x]
        lines[k] = "position = [" + ", ".join(repr(v) for v in x) + "]"
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("crumble")
    ap.add_argument("work")
    ap.add_argument("--runs", type=int, default=16)
    ap.add_argument("--size", type=float, default=1e-9, help="the largest move per axis, in ball radii (1e-9)")
    a = ap.parse_args()
    a.crumble = str(Path(a.crumble).resolve())  # the runs start in the case folders
    work = Path(a.work)
    subprocess.run([a.crumble, "oracle", "export", CASE, str(work)], check=True, capture_output=True)
    ref_dir = work / CASE
    scene = (ref_dir / "scene.toml").read_text()
    ref, ok = run(a.crumble, ref_dir)
    outside = [] if ok else ["reference"]
    names = list(ref)
    print("run            " + " ".join(f"{n:>22}" for n in names))
    print("reference      " + " ".join(f"{ref[n]:>22.6g}" for n in names))
    groups = {"perturbed": [], "speed": []}
    for seed in range(1, a.runs + 1):
        d = work / f"perturbed_{seed}"
        d.mkdir(parents=True, exist_ok=True)
        (d / "scene.toml").write_text(perturbed(scene, seed, a.size))
        v, ok = run(a.crumble, d)
        outside += [] if ok else [d.name]
        groups["perturbed"].append(v)
        print(f"perturbed {seed:<4} " + " ".join(f"{v[n]:>22.6g}" for n in names))
    speed = float(re.search(r'name = "top"\n(?:.*\n)*?velocity = \[0, 0, (\S+)\]', scene).group(1))
    steps = int(re.search(r"^steps = (\d+)", scene, re.M).group(1))
    for f in (0.9, 1.1):
        d = work / f"speed_{f}"
        d.mkdir(parents=True, exist_ok=True)
        (d / "scene.toml").write_text(scene)
        v, ok = run(a.crumble, d, [f"wall.top.velocity=[0, 0, {speed * f!r}]", f"wall.bottom.velocity=[0, 0, {-speed * f!r}]",
                               f"stage.crush.steps={round(steps / f)}"])
        outside += [] if ok else [d.name]
        groups["speed"].append(v)
        print(f"speed x{f:<5} " + " ".join(f"{v[n]:>22.6g}" for n in names))
    for g, runs in groups.items():
        dev = [max(abs(v[n] - ref[n]) for v in runs) for n in names]
        print(f"{g + ' max|dev|':<15}" + " ".join(f"{x:>22.6g}" for x in dev))
        print(f"{g + ' rel.':<15}" + " ".join(f"{x / abs(ref[n]) if ref[n] else float('nan'):>22.3g}"
                                            for x, n in zip(dev, names)))
    if outside:
        sys.exit(f"error: outside the case's bands: {', '.join(outside)}; the bands no longer cover the spread: "
                 "measure again with more runs and widen them (src/oracle/crush_cases.cpp, docs/ORACLE.md)")
    if all(v == ref for v in groups["perturbed"]):
        sys.exit("error: every perturbed run matches the reference exactly: the perturbation did not take")
    print("every run within the case's bands")


if __name__ == "__main__":
    main()
