#!/bin/bash
# Whether two builds of hydrac simulate the same numbers (docs/simulation.md).
#
# Usage: tools/sim-identical.sh HYDRAC_BEFORE HYDRAC_AFTER
# Runs ten `hydrac sim` cases with each binary — rig4 PID and C1 on the
# generated plant, set2 with a 4 ms latency (1.2 periods: two steps of
# unequal length per period), three substeps, planar2 C1, subsea6 C2 and
# C1 on the direct engine, dual12 PID, and rig4 with one link's mass
# edited so that the direct plant runs — and compares the CSV logs byte
# for byte, the metrics JSON and the printed tables (without their wall
# times and file names). Prints what differs; exit 1 if anything does.
set -euo pipefail
[ $# -eq 2 ] || { sed -n '2,11p' "$0"; exit 2; }
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
mkdir -p "$tmp/before" "$tmp/after"
trap 'rm -rf "$tmp"' EXIT
sed "s/mass: 60 kg /mass: 61 kg /" spec/manipulators/rig4.yaml > "$tmp/rig4-edited.yaml"
cases=(
  "rig4-pid|spec/manipulators/rig4.yaml --experiment set1 --controller pid"
  "rig4-c1|spec/manipulators/rig4.yaml --experiment set1 --controller c1"
  "rig4-c1-latency|spec/manipulators/rig4.yaml --experiment set2 --controller c1 --latency 4ms"
  "rig4-substeps3|spec/manipulators/rig4.yaml --experiment set1 --controller pid --substeps 3"
  "planar2-c1|spec/manipulators/planar2.yaml --experiment set1 --controller c1"
  "subsea6-c2|spec/manipulators/subsea6.yaml --experiment set1 --controller c2"
  "subsea6-c1-direct|spec/manipulators/subsea6.yaml --experiment set1 --controller c1 --engine direct"
  "dual12-pid|spec/manipulators/dual12.yaml --experiment set1 --controller pid"
  "rig4-edited-pid|$tmp/rig4-edited.yaml --experiment set1 --controller pid"
  "rig4-edited-c1|$tmp/rig4-edited.yaml --experiment set2 --controller c1"
)
differ=0
for c in "${cases[@]}"; do
  name=${c%%|*}
  read -r -a args <<< "${c#*|}"
  for build in before after; do
    exe=$1; [ $build = after ] && exe=$2
    "$exe" sim "${args[@]}" --out "$tmp/$build/$name" > "$tmp/$build/$name.txt" 2>&1 ||
      { echo "$name: the $build build failed"; cat "$tmp/$build/$name.txt"; exit 1; }
    grep -v "wall\|^wrote " "$tmp/$build/$name.txt" > "$tmp/$build/$name.table" || true
    for j in "$tmp/$build/$name"/*.json; do
      grep -v '"wall_time"\|"real_time_factor"' "$j" > "$j.cmp"
    done
  done
  for f in "$tmp/before/$name"/*.csv "$tmp/before/$name"/*.json.cmp "$tmp/before/$name.table"; do
    g=$tmp/after/${f#"$tmp/before/"}
    cmp -s "$f" "$g" || { echo "differs: $name/$(basename "${f%.cmp}")"; differ=1; }
  done
done
[ $differ -eq 0 ] && echo "all ${#cases[@]} runs identical (logs, metrics, tables)"
exit $differ
