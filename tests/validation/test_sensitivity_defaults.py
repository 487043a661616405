#!/usr/bin/python3
"""validation/sensitivity_report.py's rule for the scene's defaults, on cases made from
validation/small_matrix (s400e3_mu0.4, s400e3_mu0.8) with their shear rows' q, eps_v and B_b
replaced by curves of the axial strain: a matrix that softens at both frictions and dilates from
0.5%; a reading that hardens at 0.4, softens at 0.8 and contracts to 2% replaces the default; the
same with B_b falling with mu leaves it, and so does one that dilates from 0.5%; a reading sheared at one friction is undecided; and
with the matrix short of a friction nothing is decided.

    test_sensitivity_defaults.py SOURCE_DIR WORK_DIR
"""
import os
import shutil

import case_copies
import script_test

src, work = script_test.start()
fail = script_test.fail
import sensitivity_report  # noqa: E402


small = os.path.join(src, "validation", "small_matrix")


def softening(scale):  # Pa: up to its peak at 2%, then down to 84% of it at 10%
    return lambda e: scale * (e / 0.02 if e < 0.02 else 1.0 - 2.0 * (e - 0.02))


def hardening(scale):  # Pa: rising to the end
    return lambda e: scale * (min(e / 0.02, 1.0) + e)


def volume(peak_at, slope):  # compression positive: contraction to peak_at, then dilation
    return lambda e: 0.2 * e if e < peak_at else 0.2 * peak_at - slope * (e - peak_at)


def breakage(rate):
    return lambda e: rate * e


def case(folder, mu, q, ev, bb):
    case_copies.copy_case(os.path.join(small, f"s400e3_mu{mu}"), os.path.join(folder, f"s400e3_mu{mu}"),
                          shear={"q": q, "volumetric_strain": ev, "bond_broken_ratio": bb})


matrix, sens = os.path.join(work, "matrix"), os.path.join(work, "sens")
case(matrix, "0.4", softening(1e6), volume(0.005, 0.3), breakage(0.05))
case(matrix, "0.8", softening(1.5e6), volume(0.005, 0.45), breakage(0.1))
good = os.path.join(sens, "good")
case(good, "0.4", hardening(1e6), volume(0.02, 0.3), breakage(0.05))
case(good, "0.8", softening(1.5e6), volume(0.02, 0.45), breakage(0.1))
flat = os.path.join(sens, "flat_breakage")
case(flat, "0.4", hardening(1e6), volume(0.02, 0.3), breakage(0.1))
case(flat, "0.8", softening(1.5e6), volume(0.02, 0.45), breakage(0.05))
early = os.path.join(sens, "early_dilation")
case(early, "0.4", hardening(1e6), volume(0.005, 0.3), breakage(0.05))
case(early, "0.8", softening(1.5e6), volume(0.005, 0.45), breakage(0.1))
case(os.path.join(sens, "one_friction"), "0.4", hardening(1e6), volume(0.02, 0.3), breakage(0.05))


def rule(matrix_dir, out):
    sensitivity_report.main([sens, matrix_dir, "--out", out])
    with open(os.path.join(out, "README.md")) as f:
        section = f.read().split("## The scene's defaults", 1)[1]
    return {line[2:].split(":", 1)[0]: line.split(":", 1)[1].strip() for line in section.splitlines()
            if line.startswith("- ")}


got = rule(matrix, os.path.join(work, "out"))
want = {"good": "claims 3 and 4 reproduced, friction trends kept: replaces the default",
        "flat_breakage": "claims 3 and 4 reproduced, friction trends not kept: leaves the default",
        "early_dilation": "claims 3 and 4 not both reproduced, friction trends kept: leaves the default",
        "one_friction": "not sheared at both frictions yet, undecided",
        "the defaults": "replaced by good"}
if got != want:
    fail(f"the rule gives {got}, expected {want}")
short = os.path.join(work, "matrix_short")
os.makedirs(short)
shutil.copytree(os.path.join(matrix, "s400e3_mu0.4"), os.path.join(short, "s400e3_mu0.4"))
got = rule(short, os.path.join(work, "out_short"))
if list(got) != ["the matrix has not finished both frictions"]:
    fail(f"with the matrix short of mu 0.8 the rule gives {got}")
print("sensitivity_report defaults: replaced by the reading that reproduces claims 3 and 4 with the trends, "
      "kept otherwise, undecided without both frictions")
