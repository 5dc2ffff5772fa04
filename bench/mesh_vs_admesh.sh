#!/usr/bin/env bash
# Load + weld + topology of a generated binary STL sphere: fdmctl info against admesh computing
# its statistics for the same file, run alternately, side by side. Prints wall time and peak
# memory (median of RUNS runs each) and the ratios.
#
# Usage: bench/mesh_vs_admesh.sh [FACETS] [RUNS]     (defaults: 1002000 facets, 5 runs)
# Needs build/bin/fdmctl (scripts/demo or scripts/test builds it), admesh and GNU time.
set -euo pipefail
cd "$(dirname "$0")/.."
facets=${1:-1002000}
runs=${2:-5}
fdmctl=build/bin/fdmctl
for tool in "$fdmctl" admesh /usr/bin/time; do
  command -v "$tool" >/dev/null || { echo "mesh_vs_admesh: $tool not found" >&2; exit 1; }
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
stl=$work/sphere.stl
"$fdmctl" generate sphere --facets "$facets" --size 254mm --out "$stl" 2>/dev/null
n=$("$fdmctl" info --json "$stl" | python3 -c 'import json,sys; print(json.load(sys.stdin)["parts"][0]["facets"]["kept"])')

measure() {  # prints "seconds kilobytes"
  /usr/bin/time -f "%e %M" -o "$work/t" "$@" >/dev/null 2>&1
  cat "$work/t"
}
: > "$work/ours"; : > "$work/theirs"
for ((i = 0; i < runs; i++)); do
  measure "$fdmctl" info "$stl" >> "$work/ours"
  measure admesh "$stl" >> "$work/theirs"
done
python3 - "$work/ours" "$work/theirs" "$n" "$runs" <<'PY'
import statistics, sys
def load(p):
    rows = [tuple(map(float, l.split())) for l in open(p) if l.strip()]
    return statistics.median(r[0] for r in rows), statistics.median(r[1] for r in rows)
ours, theirs = load(sys.argv[1]), load(sys.argv[2])
n, runs = int(sys.argv[3]), int(sys.argv[4])
print(f"binary STL sphere, {n} facets, median of {runs} runs each, run alternately")
print(f"{'':22}{'wall s':>10}{'peak MiB':>10}{'bytes/facet':>13}")
for name, (t, kb) in (("fdmctl info", ours), ("admesh (statistics)", theirs)):
    print(f"{name:22}{t:>10.3f}{kb / 1024:>10.1f}{kb * 1024 / n:>13.1f}")
print(f"fdmctl is {theirs[0] / ours[0]:.2f}x as fast as admesh; "
      f"targets: < 1.5 s, < 250 bytes/facet, faster than admesh")
ok = ours[0] < 1.5 and ours[1] * 1024 / n < 250 and ours[0] < theirs[0]
print("targets met" if ok else "TARGETS MISSED")
sys.exit(0 if ok else 1)
PY
