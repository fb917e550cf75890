#!/usr/bin/env python3
"""Per spec × experiment × joint: e_max and ITAE of pid, c1, c2 from
`hydrac compare --json`, at the spec's latency and at zero latency, and
C1's latency sensitivity. Prints Markdown (docs/gains.md's tables).

Usage: tools/gains-table.py [HYDRAC_BINARY]            (default target/release/hydrac)
       tools/gains-table.py --rule-only [HYDRAC_BINARY]
       (each spec with its `controller.joint_gains` removed: every gain from
       the design rule, as a new user's spec without gains)
       tools/gains-table.py --sweeps RUNS [HYDRAC_BINARY]
       (`hydrac sweep --runs RUNS --controllers pid,c1` per spec: e_max
       median / p90 / max, whether C1's p90 is below the PID's, C1's worst
       offside-in-band share and the flagged runs)
       Any of these may start with `--specs a,b` (default: every shipped spec).
"""
import json
import os
import subprocess
import sys

ARGS = sys.argv[1:]
SPECS = ["rig4", "planar2", "subsea6", "dual12"]
if ARGS[:1] == ["--specs"]:
    SPECS, ARGS = ARGS[1].split(","), ARGS[2:]
RULE_ONLY = ARGS[:1] == ["--rule-only"]
if RULE_ONLY:
    ARGS = ARGS[1:]
SWEEP_RUNS = None
if ARGS[:1] == ["--sweeps"]:
    SWEEP_RUNS, ARGS = ARGS[1], ARGS[2:]
HYDRAC = ARGS[0] if ARGS else "target/release/hydrac"


def without_joint_gains(text):
    """The spec text with its `controller.joint_gains` block removed."""
    out, inside = [], False
    for line in text.split("\n"):
        if line.startswith("  joint_gains:"):
            inside = True
            continue
        if inside and (line.startswith("    ") or not line.strip()):
            continue
        inside = False
        out.append(line)
    return "\n".join(out)


def compare(spec, latency=None):
    path = f"spec/manipulators/{spec}.yaml"
    if RULE_ONLY:
        # Next to the original: the spec's relative paths stay valid.
        path = f"spec/manipulators/.rule-only-{spec}.yaml"
        with open(f"spec/manipulators/{spec}.yaml") as f, open(path, "w") as g:
            g.write(without_joint_gains(f.read()))
    cmd = [HYDRAC, "compare", path, "--json"]
    if latency is not None:
        cmd += ["--latency", latency]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True)
    finally:
        if RULE_ONLY:
            os.remove(path)
    return json.loads(out.stdout)


def sweeps(runs):
    print("| spec | exp | joint | PID e_max median / p90 / max | C1 e_max median / p90 / max | C1 p90 < PID p90 | C1 offside in band, worst run |")
    print("|---|---|---|---|---|---|---|")
    below = total = 0
    for spec in SPECS:
        cmd = [HYDRAC, "sweep", f"spec/manipulators/{spec}.yaml", "--runs", runs,
               "--controllers", "pid,c1", "--json"]
        d = json.loads(subprocess.run(cmd, capture_output=True, text=True).stdout)
        for ex, e in d["experiments"].items():
            for j in e["joints"]:
                p, c = e["controllers"]["pid"][j], e["controllers"]["c1"][j]
                f = lambda m: " / ".join(f"{m['e_max'][k] * 1e3:.2f}" for k in ("median", "p90", "max"))
                ok = c["e_max"]["p90"] < p["e_max"]["p90"]
                below += ok
                total += 1
                off = c["offside_within_band"]["min"]
                print(f"| {spec} | {ex} | {j} | {f(p)} | {f(c)} | {'yes' if ok else 'no'} | "
                      f"{'-' if off is None else f'{100 * off:.1f} %'} |")
        print(f"| {spec} | | flagged runs: {len(d['flags'])}, wall {d['wall_time']:.1f} s | | | | |")
    print(f"\nC1's p90 e_max below the PID's: {below} of {total} joint × experiment cells")


def main():
    if SWEEP_RUNS:
        sweeps(SWEEP_RUNS)
        return
    totals = {"moving": 0, "c1_best": 0, "c1_beats_pid": 0}
    for spec in SPECS:
        runs = {"default": compare(spec), "zero": compare(spec, "0")}
        for timing, d in runs.items():
            print(f"\n### {spec}, latency {'spec default' if timing == 'default' else '0'}\n")
            print("| experiment | joint | PID e_max | C1 e_max | C2 e_max | PID ITAE | C1 ITAE | C2 ITAE | C1 best |")
            print("|---|---|---|---|---|---|---|---|---|")
            for ex, e in d["experiments"].items():
                for j in e["joints"]:
                    m = {c: e["runs"][c]["joints"][j] for c in ("pid", "c1", "c2")}
                    best = all(
                        m["c1"][k] < m[o][k] for o in ("pid", "c2") for k in ("e_max", "itae")
                    )
                    if timing == "default":
                        totals["moving"] += 1
                        totals["c1_best"] += best
                        totals["c1_beats_pid"] += all(m["c1"][k] < m["pid"][k] for k in ("e_max", "itae"))
                    print(
                        f"| {ex} | {j} | "
                        + " | ".join(f"{m[c]['e_max'] * 1e3:.3f}" for c in ("pid", "c1", "c2"))
                        + " | "
                        + " | ".join(f"{m[c]['itae']:.4f}" for c in ("pid", "c1", "c2"))
                        + f" | {'yes' if best else 'no'} |"
                    )
        print(f"\n{spec}: C1 latency sensitivity (e_max at the default latency / at 0)\n")
        print("| experiment | joint | C1 e_max ratio | C1 ITAE ratio |")
        print("|---|---|---|---|")
        for ex, e in runs["default"]["experiments"].items():
            z = runs["zero"]["experiments"][ex]
            for j in e["joints"]:
                a = e["runs"]["c1"]["joints"][j]
                b = z["runs"]["c1"]["joints"][j]
                print(f"| {ex} | {j} | {a['e_max'] / b['e_max']:.2f} | {a['itae'] / b['itae']:.2f} |")
    print(
        f"\nC1 below both PID and C2 in e_max and ITAE (spec latency): "
        f"{totals['c1_best']} of {totals['moving']} joint × experiment cells; "
        f"below the PID's: {totals['c1_beats_pid']} of {totals['moving']}"
    )


if __name__ == "__main__":
    main()
