"""The frame of a validation script's test: `src, work = script_test.start()` reads
`test_NAME.py SOURCE_DIR WORK_DIR`, empties WORK_DIR and puts SOURCE_DIR/validation on the
import path; `script_test.fail(message)` ends the test as failed."""
import os
import shutil
import sys


def start():
    if len(sys.argv) != 3:
        sys.exit(f"usage: {os.path.basename(sys.argv[0])} SOURCE_DIR WORK_DIR")
    src, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    sys.path.insert(0, os.path.join(src, "validation"))
    return src, work


def fail(message):
    print("FAIL:", message)
    sys.exit(1)
