#!/usr/bin/env python3
"""Instructions per simulated run, by part (docs/simulation.md).

Usage: python3 tools/sim-instructions.py [--exe SIM_BENCH] [ID ...]
Builds the simulator benchmark (`cargo bench -p hydrac-runtime --bench sim
--no-run`) unless --exe names one (e.g. an older build to compare with),
runs each benchmark ID (default: rig4_set1/pid_generated_plant,
rig4_set1/c1_generated_generated_plant, rig4_set1/pid_direct_plant,
dual12_set1/pid_generated_plant) for two seconds under valgrind's callgrind,
and prints the instructions in `simulate` per run (inclusive, runs counted by
callgrind's calls of `simulate`; only what runs inside `simulate` is
collected), then, per ID, the functions that take at least 0.5 M per run
inclusive of their callees. Counts, not seconds: the same
binary gives the same numbers whatever else the machine is doing.
"""
import re, subprocess, sys, tempfile, os

from controller_bench import bench_exe

DEFAULT = ["rig4_set1/pid_generated_plant", "rig4_set1/c1_generated_generated_plant",
           "rig4_set1/pid_direct_plant", "dual12_set1/pid_generated_plant"]

args = sys.argv[1:]
exe = None
if args[:1] == ["--exe"]:
    if len(args) < 2:
        sys.exit(__doc__)
    exe, args = args[1], args[2:]
if any(a.startswith("-") for a in args):
    sys.exit(__doc__)
ids = args or DEFAULT
if exe is None:
    exe = bench_exe("hydrac-runtime", "sim")

FN = re.compile(r"^c?fn=\((\d+)\)(?: (.*))?$")
CALLS = re.compile(r"^calls=(\d+)")
ROW = re.compile(r"^\s*([\d,]+) \([^)]*\)\s+[^\s:]*:(.*?) \[")
SIMULATE = "hydrac_runtime::sim::run::simulate"


def calls_of(profile, name):
    """How often callgrind saw `name` called."""
    names, current, n = {}, None, 0
    for line in open(profile):
        m = FN.match(line)
        if m:
            if m.group(2):
                names[m.group(1)] = m.group(2)
            if line.startswith("cfn="):
                current = names.get(m.group(1))
            continue
        m = CALLS.match(line)
        if m and current == name:
            n += int(m.group(1))
    return n


with tempfile.TemporaryDirectory() as tmp:
    print("| benchmark | instructions per run in `simulate` |")
    print("|---|---|")
    parts = {}
    for bench_id in ids:
        profile = os.path.join(tmp, "callgrind.out")
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={profile}",
                        f"--toggle-collect={SIMULATE}*", exe, "--bench", "--profile-time", "2", bench_id],
                       check=True, capture_output=True,
                       env=dict(os.environ, CARGO_TARGET_DIR=os.path.join(tmp, "criterion")))
        runs = calls_of(profile, SIMULATE)
        if runs == 0:
            sys.exit(f"{bench_id}: no call of `simulate` (is the ID right?)")
        table = subprocess.run(["callgrind_annotate", "--inclusive=yes", profile],
                               check=True, capture_output=True, text=True).stdout
        rows = []
        for line in table.splitlines():
            m = ROW.match(line)
            if m:
                rows.append((int(m.group(1).replace(",", "")) / runs, m.group(2)))
        totals = re.search(r"^\s*([\d,]+) \S+\s+PROGRAM TOTALS", table, re.M)
        total = int(totals.group(1).replace(",", "")) / runs
        print(f"| {bench_id} | {total / 1e6:.1f} M |")
        # The frames above `simulate` (criterion, main) carry its whole cost.
        outer = re.compile(r"criterion|main|lang_start|backtrace|alloca|^0x")
        parts[bench_id] = [(v, n) for v, n in rows
                           if v >= 0.5e6 and n != SIMULATE and not outer.search(n)]
    for bench_id, rows in parts.items():
        print(f"\n{bench_id}, inclusive per run:")
        for v, name in rows:
            print(f"  {v / 1e6:6.2f} M  {name[:100]}")
