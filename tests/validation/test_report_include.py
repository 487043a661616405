#!/usr/bin/python3
"""validation/report.py --include: another report's README becomes a section of the report, its
title line dropped, its headings one level down, its relative links and images pointing at the
same files from the report's folder, and links with a scheme or an anchor left as they are.

    test_report_include.py SOURCE_DIR WORK_DIR
"""
import os

import script_test

src, work = script_test.start()
fail = script_test.fail
import report  # noqa: E402


study, reports = os.path.join(work, "validation", "study"), os.path.join(work, "validation", "matrix")
os.makedirs(study)
os.makedirs(reports)
open(os.path.join(study, "curves.png"), "wb").close()
readme = os.path.join(study, "README.md")
with open(readme, "w") as f:
    f.write("# The study\n\nA table.\n\n## Its claims\n\n![curves](curves.png) and [the web](https://example.org/a)"
            " and [below](#its-claims)\n")
rel = lambda path: os.path.relpath(path, reports)
lines = report.included("A study", readme, rel)
if lines[0] != "## A study\n" or any(line.startswith("# The study") for line in lines):
    fail(f"title: {lines[:2]}")
if "### Its claims" not in lines:
    fail(f"the README's heading is not one level down: {lines}")
body = next(line for line in lines if "curves" in line)
image = body.split("](", 1)[1].split(")", 1)[0]
if not os.path.samefile(os.path.join(reports, image), os.path.join(study, "curves.png")):
    fail(f"the image link {image} does not lead to the study's curves.png from the report")
if "(https://example.org/a)" not in body or "(#its-claims)" not in body:
    fail(f"a link with a scheme or an anchor was rewritten: {body}")
print("report --include: title dropped, headings down, relative links rewritten, others kept")
