#!/usr/bin/env bash
# STL to machine program and G-code for a 100 mm sphere of about 1,000,000 facets: fdmctl plan
# (local adaptive slicing, the thesis' parameters, solid raster fill, one perimeter) against
# PrusaSlicer 2.5 slicing the same file to G-code at 0.2 mm layers with 100 % rectilinear fill,
# run alternately. Prints wall time and peak memory (median of RUNS runs each), the ratios, and
# fdmctl's time per z step. PrusaSlicer is skipped when it is not installed
# (apt-get install -y prusa-slicer).
#
# Usage: bench/plan_vs_prusaslicer.sh [FACETS] [RUNS]    (defaults: 1000000 facets, 3 runs)
# Needs build/bin/fdmctl and GNU time (/usr/bin/time).
set -euo pipefail
cd "$(dirname "$0")/.."
facets=${1:-1000000}
runs=${2:-3}
fdmctl=build/bin/fdmctl
for tool in "$fdmctl" /usr/bin/time; do
  command -v "$tool" >/dev/null || { echo "plan_vs_prusaslicer: $tool not found" >&2; exit 1; }
done
prusa=$(command -v prusa-slicer || true)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
stl=$work/sphere.stl
"$fdmctl" generate sphere --facets "$facets" --size 100mm --out "$stl" 2>/dev/null

measure() {  # NAME COMMAND...: appends "seconds kilobytes" to $work/NAME
  local name=$1
  shift
  /usr/bin/time -f "%e %M" -o "$work/t" "$@" >"$work/$name.out" 2>&1 ||
    { echo "plan_vs_prusaslicer: $name failed:" >&2; tail -20 "$work/$name.out" >&2; exit 1; }
  cat "$work/t" >> "$work/$name"
}
: > "$work/ours"
: > "$work/theirs"
for ((i = 0; i < runs; i++)); do
  rm -rf "$work/plan"
  measure ours "$fdmctl" plan "$stl" --method local --gcode --no-layer-svgs --quiet --json \
    --out "$work/plan"
  if [[ -n "$prusa" ]]; then
    measure theirs "$prusa" -g --layer-height 0.2 --first-layer-height 0.2 --fill-density 100% \
      --fill-pattern rectilinear --output "$work/prusa.gcode" "$stl"
  fi
done
steps=$(sed -n 's/.*"z_steps": \([0-9]*\).*/\1/p' "$work/ours.out" | head -1)
median() { sort -n -k"$2" "$1" | awk -v k="$2" '{v[NR] = $k} END {print v[int((NR + 1) / 2)]}'; }
t_ours=$(median "$work/ours" 1)
m_ours=$(median "$work/ours" 2)
echo "binary STL sphere of 100 mm, $facets facets requested, median of $runs runs"
printf '%-44s %10s %10s %12s\n' "" "wall s" "peak MiB" "z steps"
printf '%-44s %10.2f %10.1f %12s\n' "fdmctl plan (local, program + G-code)" "$t_ours" \
  "$(awk -v k="$m_ours" 'BEGIN {print k / 1024}')" "$steps"
awk -v t="$t_ours" -v n="$steps" 'BEGIN {printf "fdmctl: %.1f ms per z step\n", 1000 * t / n}'
if [[ -z "$prusa" ]]; then
  echo "prusa-slicer is not installed: the comparison is skipped (apt-get install -y prusa-slicer)"
  exit 0
fi
t_theirs=$(median "$work/theirs" 1)
m_theirs=$(median "$work/theirs" 2)
layers=$(grep -c '^;LAYER_CHANGE' "$work/prusa.gcode" || true)
printf '%-44s %10.2f %10.1f %12s\n' "prusa-slicer -g (0.2 mm, 100 % rectilinear)" "$t_theirs" \
  "$(awk -v k="$m_theirs" 'BEGIN {print k / 1024}')" "$layers"
awk -v to="$t_ours" -v tt="$t_theirs" -v mo="$m_ours" -v mt="$m_theirs" 'BEGIN {
  printf "fdmctl is %.2fx as fast and uses %.2f of the memory; targets: 3x as fast, half the memory\n",
         tt / to, mo / mt
  ok = (tt / to >= 3) && (mo / mt <= 0.5)
  print ok ? "targets met" : "TARGETS MISSED"
  exit ok ? 0 : 1
}'
