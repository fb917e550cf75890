#!/usr/bin/env python3
"""Per spec × experiment × joint: e_max and ITAE of pid, c1, c2 from
`hydrac compare --json`, at the spec's latency and at zero latency, and
C1's latency sensitivity. Prints Markdown (docs/gains.md's tables).

Usage: tools/gains-table.py [HYDRAC_BINARY]   (default target/release/hydrac)
"""
import json
import subprocess
import sys

HYDRAC = sys.argv[1] if len(sys.argv) > 1 else "target/release/hydrac"
SPECS = ["rig4", "planar2", "subsea6"]


def compare(spec, latency=None):
    cmd = [HYDRAC, "compare", f"spec/manipulators/{spec}.yaml", "--json"]
    if latency is not None:
        cmd += ["--latency", latency]
    out = subprocess.run(cmd, capture_output=True, text=True)
    return json.loads(out.stdout)


def main():
    totals = {"moving": 0, "c1_best": 0}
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
        f"{totals['c1_best']} of {totals['moving']} joint × experiment cells"
    )


if __name__ == "__main__":
    main()
