#!/usr/bin/python3
"""validation/prep_speed_report.py on runs made from a committed case of validation/small_matrix
(s400e3_mu0.4): a tagged preparation whose seeds are those of the default keeps the response;
one whose q is 50% higher in every shear row does not, on q alone; the isotropic steps are the
case's; a full-specimen preparation folder is listed with its steps, also before any tagged run
exists (then nothing is judged).

    test_prep_speed_report.py SOURCE_DIR WORK_DIR
"""
import json
import os

import case_copies
import script_test

src, work = script_test.start()
fail = script_test.fail
import prep_speed_report  # noqa: E402


matrix = os.path.join(src, "validation", "small_matrix")
case = os.path.join(matrix, "s400e3_mu0.4")
runs = os.path.join(work, "runs")
# The default's seeds apart by 10% in q, so its range is 10% of q wherever q is.
case_copies.copy_case(case, os.path.join(runs, "n40_seed1"), 1.0)
case_copies.copy_case(case, os.path.join(runs, "n40_seed2"), 1.1)
case_copies.copy_case(case, os.path.join(runs, "n40_seed1_same"), 1.0)
case_copies.copy_case(case, os.path.join(runs, "n40_seed2_same"), 1.1)
case_copies.copy_case(case, os.path.join(runs, "n40_seed1_higher"), 1.5)
steps = json.load(open(os.path.join(case, "summary.json")))["stages"][0]["steps"]


def verdict(tag, *extra):
    out = os.path.join(work, tag)
    prep_speed_report.main([runs, "--size", "40", "--tag", tag, "--out", out, *extra])
    with open(os.path.join(out, "README.md")) as f:
        return f.read()


same = verdict("same", "--full", os.path.join(matrix, "prep_s400e3"))
if "Verdict: `same` keeps" not in same or "q 0.00, eps_v 0.00, B_b 0.00" not in same:
    fail("identical seeds do not keep the response:\n" + same)
if f"| same | 2 | {steps:,} ({steps:,}-{steps:,}) |" not in same:
    fail(f"isotropic steps of the tagged runs are not {steps:,}")
if f"| prep_s400e3 | prepared | {steps:,} |" not in same:
    fail("the full-specimen preparation is not listed with its steps")
higher = verdict("higher")
# q 1.5 against the default's mean 1.05: 0.45 q off against a range of 0.1 q, 4.5 allowances.
if "Verdict: `higher` does not keep" not in higher or "q 4.50, eps_v 0.00, B_b 0.00" not in higher:
    fail("q 50% higher keeps the response:\n" + higher)
# Before the sheared runs exist the preparations' cost is still listed, and nothing is judged.
early = verdict("none", "--full", "the default=" + os.path.join(matrix, "prep_s400e3"))
if "Not yet judged" not in early or "Verdict" in early or f"| the default | prepared | {steps:,} |" not in early:
    fail("with no tagged runs the report judges, or leaves out the full preparation:\n" + early)
print("prep_speed_report: identical seeds keep the response, q +50% does not, steps listed; "
      "nothing judged before the runs exist")
