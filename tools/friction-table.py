#!/usr/bin/env python3
"""Cylinder friction against its joint-space approximation on the same plant (docs/simulation.md).

Usage: python3 tools/friction-table.py  (runs ./target/release/hydrac compare twice; build it first)
"""
import json, subprocess, sys

H = "./target/release/hydrac"
def run(*args):
    return json.loads(subprocess.run([H, "compare", *args, "--engine", "direct", "--json"], check=True, capture_output=True).stdout)
a = run("docs/examples/crane2.yaml")
b = run("docs/examples/crane2_joint_friction.yaml", "--plant", "docs/examples/crane2.yaml")
print("| experiment | controller | joint | e_max cyl / joint-approx [mrad] | Δ | ITAE cyl / joint-approx | Δ | RMS cyl / joint-approx [mrad] | Δ |")
print("|---|---|---|---|---|---|---|---|---|")
for ex in a['experiments']:
  for c in ['c1','c1_noadapt','c2']:
    for j in ['lift','fold']:
      x=a['experiments'][ex]['runs'][c]['joints'][j]; y=b['experiments'][ex]['runs'][c]['joints'][j]
      d=lambda k: 100*(y[k]-x[k])/y[k]
      print(f"| {ex} | {c} | {j} | {x['e_max']*1e3:.3f} / {y['e_max']*1e3:.3f} | {d('e_max'):+.1f} % | {x['itae']:.5f} / {y['itae']:.5f} | {d('itae'):+.1f} % | {x['rms']*1e3:.3f} / {y['rms']*1e3:.3f} | {d('rms'):+.1f} % |")
