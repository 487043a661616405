#!/usr/bin/env python3
"""Instruction mix of one function from a callgrind profile (a benchmark tool, not a test).

    instruction_mix.py CALLGRIND_OUT DISASSEMBLY UNITS

CALLGRIND_OUT: `valgrind --tool=callgrind --dump-instr=yes --toggle-collect='FUNCTION*' ...`;
DISASSEMBLY: `objdump -d --no-show-raw-insn -C BINARY`, cut to FUNCTION (the lines from its
label to the next blank line); UNITS: what to divide by (bonds x steps, contacts x steps).
Prints the executed instructions per unit in six classes: arithmetic (the laws' adds,
multiplies, divisions, square roots, compares and sign masks), vector loads, stores and
shuffles (gathers, bond rows, transposes, the scatter onto balls), vector stack traffic (spills
and the batch's arrays), vector register copies, integer work (addresses, indices, the loop,
branches) and integer stack traffic.
"""
import collections
import re
import sys

ARITHMETIC = {"vmulpd", "vaddpd", "vsubpd", "vdivpd", "vsqrtpd", "vxorpd", "vandpd", "vandnpd", "vorpd",
              "vblendvpd", "vcmppd", "vmaxpd", "vminpd", "vmulsd", "vaddsd", "vsubsd", "vdivsd",
              "vsqrtsd", "vcomisd", "vucomisd", "vmaxsd", "vminsd", "vxorps", "vandps"}
VECTOR_MOVES = {"vmovsd", "vmovhpd", "vmovlpd", "vinsertf128", "vunpckhpd", "vunpcklpd", "vperm2f128",
                "vextractf128", "vbroadcastsd", "vmovq", "vpermpd", "vshufpd", "vmovddup", "vmovupd",
                "vmovapd", "vmovdqu", "vmovdqa", "vmovhps", "vmovlps", "vmovups", "vmovaps"}


def executed(path):
    """Instruction address -> times executed (callgrind's 'positions: instr line' records)."""
    counts = collections.Counter()
    last = 0
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) < 3 or line[0] not in "0123456789+-*":
                continue
            a = parts[0]
            if a.startswith("0x"):
                addr = int(a, 16)
            elif a[0] in "+-":
                addr = last + int(a)
            elif a == "*":
                addr = last
            else:
                continue
            last = addr
            counts[addr] += int(parts[2])
    return counts


def disassembly(path):
    ops = {}
    with open(path) as f:
        for line in f:
            m = re.match(r"\s*([0-9a-f]+):\s+(\S+)\s*(.*)", line)
            if m:
                ops[int(m.group(1), 16)] = (m.group(2), m.group(3))
    return ops


def kind(mnemonic, operands):
    stack = "rsp" in operands or "rbp" in operands
    if mnemonic in ARITHMETIC:
        return "arithmetic"
    if mnemonic in VECTOR_MOVES:
        if stack:
            return "vector stack traffic"
        if mnemonic in ("vmovapd", "vmovaps") and "(" not in operands:
            return "vector register copies"
        return "vector loads, stores, shuffles"
    return "integer stack traffic" if stack else "integer work"


def main(argv):
    if len(argv) != 4:
        sys.exit(__doc__)
    counts, ops, units = executed(argv[1]), disassembly(argv[2]), float(argv[3])
    classes = collections.Counter()
    for addr, n in counts.items():
        if addr in ops:
            classes[kind(*ops[addr])] += n
    total = sum(classes.values())
    if total == 0:
        sys.exit("instruction_mix.py: no executed instruction of the profile lies in the disassembly")
    print(f"{total / units:.1f} instructions per unit")
    for k, n in classes.most_common():
        print(f"  {k:32s} {n / units:7.1f}")


if __name__ == "__main__":
    main(sys.argv)
