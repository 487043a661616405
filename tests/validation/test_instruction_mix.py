#!/usr/bin/python3
"""validation/bench/instruction_mix.py on a hand-made callgrind profile and disassembly: the
compressed addresses of callgrind's 'positions: instr line' records (absolute, +n, -n, '*')
resolve to the right instructions, repeated records add up, and each instruction lands in its
class (an arithmetic op, a gather load, a spill, a register copy, integer work); an
instruction the disassembly lacks is left out.

    test_instruction_mix.py SOURCE_DIR WORK_DIR
"""
import io
import os
import contextlib

import script_test

src, work = script_test.start()
fail = script_test.fail
import sys  # noqa: E402
sys.path.insert(0, os.path.join(src, "validation", "bench"))
import instruction_mix  # noqa: E402

os.makedirs(work)
disassembly = """
0000000000001000 <f>:
    1000:\tvmulpd %ymm1,%ymm2,%ymm3
    1004:\tvmovhpd 0x8(%rax,%r9,8),%xmm3,%xmm3
    100a:\tvmovapd %ymm1,0x480(%rsp)
    1013:\tvmovapd %ymm1,%ymm2
    1017:\tlea    (%rcx,%rcx,2),%r9
    101b:\tmov    0x560(%rsp),%rdi
"""
# fn records: 0x1000 twice (3 + 1), +4 -> 0x1004, * -> 0x1004 again, +6 -> 0x100a, +9 -> 0x1013,
# +4 -> 0x1017, -23 -> 0x1000, 0x101b absolute, 0x2000 outside the function.
profile = """positions: instr line
events: Ir
fn=(1) f
0x1000 10 3
0x1000 10 1
+4 11 5
* 11 2
+6 12 7
+9 12 11
+4 13 13
-23 10 17
0x101b 14 19
0x2000 15 100
"""
paths = [os.path.join(work, n) for n in ("callgrind.out", "f.s")]
for path, text in zip(paths, (profile, disassembly)):
    with open(path, "w") as f:
        f.write(text)

counts = instruction_mix.executed(paths[0])
expected = {0x1000: 21, 0x1004: 7, 0x100a: 7, 0x1013: 11, 0x1017: 13, 0x101b: 19, 0x2000: 100}
if dict(counts) != expected:
    fail(f"executed counts {dict(counts)}, expected {expected}")

out = io.StringIO()
with contextlib.redirect_stdout(out):
    instruction_mix.main(["instruction_mix.py", paths[0], paths[1], "2"])
lines = {line.rsplit(None, 1)[0].strip(): line.rsplit(None, 1)[1] for line in out.getvalue().splitlines()[1:]}
want = {"arithmetic": "10.5", "vector loads, stores, shuffles": "3.5", "vector stack traffic": "3.5",
        "vector register copies": "5.5", "integer work": "6.5", "integer stack traffic": "9.5"}
if lines != want or not out.getvalue().startswith("39.0 instructions per unit"):
    fail(f"classes per unit:\n{out.getvalue()}expected {want} and 39.0 in all (0x2000 left out)")
print("instruction_mix: compressed addresses resolved, repeats summed, six classes, outsiders left out")
