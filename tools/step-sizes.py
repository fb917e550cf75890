#!/usr/bin/env python3
"""Machine code size of every generated controller step (docs/compiler.md).

Usage: python3 tools/step-sizes.py
Builds the controller benchmark (`cargo bench -p hydrac-codegen --bench
controller --no-run`, the optimized code the benchmark times) and prints, per
shipped spec and controller, the size of `step_into` in bytes and its
instruction count (`nm -S`, `objdump -d`; binutils), as a Markdown table.
"""
import re, subprocess

from controller_bench import controller_bench_exe

exe = controller_bench_exe()

symbols = subprocess.run(["nm", "-S", "-C", exe], check=True, capture_output=True, text=True).stdout
rows = []
for line in symbols.splitlines():
    parts = line.split(maxsplit=3)
    if len(parts) != 4:
        continue
    m = re.fullmatch(r"hydrac_(\w+)::(c1|c2|coupled)::step_into", parts[3])
    if m:
        size = int(parts[1], 16)
        asm = subprocess.run(["objdump", "-d", "--no-show-raw-insn", "-C", exe,
                              f"--disassemble={parts[3]}"],
                             check=True, capture_output=True, text=True).stdout
        insns = sum(1 for l in asm.splitlines() if re.match(r"\s+[0-9a-f]+:\t", l))
        rows.append((m.group(1), m.group(2), size, insns))
order = {"c1": 0, "c2": 1, "coupled": 2}
print("| spec | controller | step_into [bytes] | instructions |")
print("|---|---|---|---|")
for spec, ctl, size, insns in sorted(rows, key=lambda r: (r[0], order[r[1]])):
    print(f"| {spec} | {ctl} | {size:,} | {insns:,} |")
