#!/usr/bin/env python3
"""Generated C1 step before/after two builds, alternated (docs/compiler.md).

Usage: python3 tools/step-ab.py BEFORE_EXE AFTER_EXE [RUNS]
Runs the two controller benchmark executables (`cargo bench -p
hydrac-codegen --bench controller --no-run` of two commits, e.g. one built in
a `git worktree` with its own CARGO_TARGET_DIR) one after the other RUNS
times (default 10), each `--bench c1_step --warm-up-time 1
--measurement-time 2`, and prints per spec the generated step's minimum
(median) time of either build, the median over the pairs of after / before,
and the median generated / direct ratio of either build. Alternating pairs
is what makes the comparison fair on a VM whose speed drifts by tens of per
cent over minutes: a drift moves both halves of a pair.
"""
import os, re, statistics, subprocess, sys, tempfile

if len(sys.argv) not in (3, 4):
    sys.exit(__doc__)
exes = {"before": sys.argv[1], "after": sys.argv[2]}
runs = int(sys.argv[3]) if len(sys.argv) == 4 else 10
LINE = re.compile(r"^(\w+)/c1_step/(generated|direct)\s*time:\s+\[\S+ \S+ ([\d.]+) (\S+)")

times = {v: {} for v in exes}  # build -> (spec, kind) -> [µs per run]
with tempfile.TemporaryDirectory() as tmp:
    for _ in range(runs):
        for build, exe in exes.items():
            env = dict(os.environ, CARGO_TARGET_DIR=os.path.join(tmp, build))
            out = subprocess.run(
                [exe, "--bench", "c1_step", "--noplot", "--warm-up-time", "1",
                 "--measurement-time", "2"],
                check=True, capture_output=True, text=True, env=env).stdout
            # criterion wraps a long id onto its own line: join it back.
            text = re.sub(r"\n\s+time:", " time:", out)
            for line in text.splitlines():
                m = LINE.match(line.strip())
                if m:
                    spec, kind, t, unit = m.groups()
                    scale = {"ns": 1e-3, "µs": 1.0, "us": 1.0, "ms": 1e3}[unit]
                    times[build].setdefault((spec, kind), []).append(float(t) * scale)

specs = sorted({s for (s, _) in times["before"]},
               key=lambda s: ["planar2", "rig4", "subsea6", "dual12"].index(s)
               if s in ["planar2", "rig4", "subsea6", "dual12"] else 99)
print(f"| spec | generated, min (median) before → after | after / before, median pair "
      f"| ratio to direct, median ({runs} runs) |")
print("|---|---|---|---|")
for spec in specs:
    def stats(build):
        g = times[build][(spec, "generated")]
        d = times[build][(spec, "direct")]
        return g, min(g), statistics.median(g), statistics.median(b / a for a, b in zip(g, d))
    gb, minb, medb, rb = stats("before")
    ga, mina, meda, ra = stats("after")
    pair = statistics.median(a / b for a, b in zip(ga, gb))
    print(f"| {spec} | {minb:.3f} ({medb:.3f}) → {mina:.3f} ({meda:.3f}) µs | {pair:.2f} "
          f"| {rb:.1f}× → {ra:.1f}× |")
