#!/usr/bin/python3
"""validation/size_report.py on size runs made from a committed case of validation/small_matrix
(s400e3_mu0.4), which also stands in for the full specimen: two seeds identical to it deviate by
0.0% and are within 10%, so theirs is the smallest size; a size whose q is 20% higher in every
shear row is out on q alone; a --golden case is judged like a size; bonds broken in the
preparation are given as a share of the bonds, and of them those gone by the first history row;
a tagged folder (size_study.sh --tag) is left out; the golden sweep's cost at each size follows
from the step counts.

    test_size_report.py SOURCE_DIR WORK_DIR
"""
import json
import os

import case_copies
import script_test

src, work = script_test.start()
fail = script_test.fail
import size_report  # noqa: E402


case = os.path.join(src, "validation", "small_matrix", "s400e3_mu0.4")
runs, out = os.path.join(work, "runs"), os.path.join(work, "out")


def size_run(name, q_factor=1.0, broken=0, broken_first=0):
    case_copies.copy_case(case, os.path.join(runs, name), q_factor, broken, broken_first)


bonds = json.load(open(os.path.join(case, "summary.json")))["stages"][0]["bonds_intact_at_start"]
size_run("n40_seed1")
size_run("n40_seed2", broken=bonds // 10, broken_first=bonds // 20)  # 10% and 5% (7238 bonds: 723, 361)
size_run("n140_seed1", q_factor=1.2)
size_run("n40_seed3_cap1.0", q_factor=2.0)
size_report.main([runs, case, "--golden", case, "--out", out])

with open(os.path.join(out, "README.md")) as f:
    text = f.read()
rows = {line.split("|")[1].strip(): [c.strip() for c in line.split("|")[2:-1]]
        for line in text.splitlines() if line.startswith("| ") and not line.startswith("| agglomerates")}
golden = rows.pop("golden: 40 in `scenes/small_triaxial.toml`, to 10%", None)
if golden is None or golden[3:7] != ["0.0%", "0.0%", "0.0%", "yes"]:
    fail(f"the golden case, the full one itself, is not a row with no deviation: {golden}")
if sorted(rows) != ["140", "40", "562 (full)"]:
    fail(f"rows {sorted(rows)}: the tagged run or a size is misplaced")
seeds, _, _, q_dev, v_dev, b_dev, within, prep, first, sweep = rows["40"]
if seeds != "2" or (q_dev, v_dev, b_dev, within) != ("0.0%", "0.0%", "0.0%", "yes"):
    fail(f"identical seeds: {rows['40']}")
share, share_first = 100 * (bonds // 10) / bonds / 2, 100 * (bonds // 20) / bonds / 2  # means over 2 seeds
if prep != f"{share:.2f}% (0.00-{2 * share:.2f}%)" or first != f"{share_first:.2f}% (0.00-{2 * share_first:.2f}%)":
    fail(f"bonds broken in preparation: {prep}, {first}")
q_dev, v_dev, b_dev, within = rows["140"][3:7]
# 20% higher q everywhere: off by 20% of q where q is largest, less where the grid misses it.
if not (10.0 < float(q_dev.rstrip("%")) <= 20.0) or (v_dev, b_dev, within) != ("0.0%", "0.0%", "no"):
    fail(f"q 20% higher: {rows['140']}")
# The golden sweep's cost from the summary alone: the case ends at 10%, so its four shears are
# its whole shear stage; one preparation, then the four two at a time.
summary = json.load(open(os.path.join(case, "summary.json")))
steps = {st["name"]: st["steps"] for st in summary["stages"]}
minutes = summary["balls"] * (steps["isotropic"] + 2 * steps["shear"]) * size_report.NS_PER_BALL_STEP * 1e-9 / 60
if sweep != f"{minutes:.0f}" or golden[9] != sweep:
    fail(f"golden sweep minutes {sweep} (golden row {golden[9]}), expected {minutes:.0f}")
if "Smallest size within 10%: 40." not in text:
    fail("the smallest size within 10% is not 40")
print("size_report: identical seeds within 10%, q +20% out on q alone, bonds broken in preparation shared out, "
      "tags left out, the golden sweep's cost from the steps")
