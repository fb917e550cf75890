#!/usr/bin/env python3
"""Instructions and instruction-cache misses per generated C1 step (docs/compiler.md).

Usage: python3 tools/step-fetch.py [--exe CONTROLLER_BENCH]
Builds the controller benchmark (`cargo bench -p hydrac-codegen --bench
controller --no-run`) unless --exe names one (e.g. an older build to compare
with), runs each spec's `c1_step/generated` benchmark for one second under
`valgrind --tool=callgrind --cache-sim=yes --I1=32768,8,64` (a 32 KB, 8-way L1
instruction cache), and prints per step the instructions executed (inclusive
of the functions the step calls) and the L1i misses, from the calls callgrind
counted into `step_into`. Counts, not seconds: the same binary gives the same
numbers whatever else the machine is doing.
"""
import os, re, subprocess, sys, tempfile

from controller_bench import controller_bench_exe

SPECS = ["planar2", "rig4", "subsea6", "dual12"]

exe = None
if len(sys.argv) == 3 and sys.argv[1] == "--exe":
    exe = sys.argv[2]
elif len(sys.argv) != 1:
    sys.exit(__doc__)
if exe is None:
    exe = controller_bench_exe()

print("| spec | C1 `step_into` instructions / step | L1i misses / step |")
print("|---|---|---|")
with tempfile.TemporaryDirectory() as tmp:
    for spec in SPECS:
        out = os.path.join(tmp, f"callgrind.{spec}")
        subprocess.run(
            ["valgrind", "--tool=callgrind", "--cache-sim=yes", "--I1=32768,8,64",
             f"--callgrind-out-file={out}", exe, "--bench", "--profile-time", "1",
             f"{spec}/c1_step/generated"],
            check=True, capture_output=True)
        tree = subprocess.run(
            ["callgrind_annotate", "--inclusive=yes", "--tree=caller", out],
            check=True, capture_output=True, text=True).stdout
        # The caller line into step_into (criterion's Bencher::iter): the
        # inclusive counts (Ir Dr Dw I1mr ...) and the call count.
        lines = tree.splitlines()
        row = None
        for caller, callee in zip(lines, lines[1:]):
            if "< " not in caller or "Bencher" not in caller \
                    or f"*  ???:hydrac_{spec}::c1::step_into " not in callee:
                continue
            counts, _, rest = caller.partition("< ")
            cols = [0 if t == "." else int(t.replace(",", ""))
                    for t in counts.split() if "(" not in t and "%" not in t]
            calls = int(re.search(r"\(([\d,]+)x\)", rest).group(1).replace(",", ""))
            row = (cols[0] / calls, cols[3] / calls)
            break
        if row is None:
            sys.exit(f"{spec}: no step_into call from the benchmark in callgrind's output")
        print(f"| {spec} | {row[0]:,.0f} | {row[1]:,.0f} |")
