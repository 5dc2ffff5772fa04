#!/usr/bin/env bash
# fdmctl plan as a user runs it: exit codes, messages, the output folder (whole or absent),
# byte-identical programs across runs, G-code, the calibration database or the built-in defaults.
# Usage: fdmctl_plan_test.sh FDMCTL
set -u
fdmctl=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
source "$(dirname "$0")/../cli/cli_test_lib.sh"
cd "$tmp"

expect 0 "plan help" -- "$fdmctl" plan --help
contains "--profile P"
expect 64 "plan without files" -- "$fdmctl" plan --out o
expect 0 "generate sphere" -- "$fdmctl" generate sphere --size 0.5in --facets 4000 --out s.stl
expect 0 "generate block" -- "$fdmctl" generate block --size 0.5in --out b.stl
expect 64 "plan without --out" -- "$fdmctl" plan s.stl
contains "--out DIR is required"
expect 64 "bad method" -- "$fdmctl" plan s.stl --out o --method sideways
expect 64 "length without unit" -- "$fdmctl" plan s.stl --out o --road-width 0.5
contains "--road-width"
expect 64 "perimeters out of range" -- "$fdmctl" plan s.stl --out o --perimeters 0
expect 64 "split band of zero" -- "$fdmctl" plan s.stl --out o --method local-split --split-band 0in
contains "split band"
expect 64 "split band of one road width" -- "$fdmctl" plan s.stl --out o --method local-split --split-band 0.020in
contains "narrower than two road widths"
expect 66 "missing part" -- "$fdmctl" plan none.stl --out o
contains "none.stl"
printf 'solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nendloop\nendfacet\nendsolid x\n' > bad.stl
expect 65 "broken part" -- "$fdmctl" plan bad.stl --out o
[[ ! -e o ]] && passes=$((passes + 1)) || { echo "FAIL: a failed plan left o/"; failures=$((failures + 1)); }
expect 0 "generate a block wider than the envelope" -- "$fdmctl" generate block --size 300mm --out big.stl
expect 65 "part outside the envelope" -- "$fdmctl" plan big.stl --out o
contains "envelope"
expect 66 "unknown profile without a database" -- "$fdmctl" plan s.stl --out o --profile nope
expect 74 "output folder below a regular file" -- "$fdmctl" plan s.stl --out s.stl/o --quiet
contains "s.stl/"
# The output folder replaces only a folder that an earlier run wrote.
mkdir mine; echo notes > mine/notes.txt
expect 64 "plan into a folder that no run wrote" -- "$fdmctl" plan s.stl --out mine --quiet
contains "holds files that no earlier run wrote"
[[ $(cat mine/notes.txt) == notes ]] && passes=$((passes + 1)) || { echo "FAIL: plan touched a folder it did not own"; failures=$((failures + 1)); }

expect 0 "plan two parts, all methods, G-code" -- "$fdmctl" plan s.stl b.stl --out o --gcode --quiet
contains "built-in defaults"
contains "local saves"
contains "est. time"
contains "local-split: fabrication time"
for m in uniform conventional local local-split; do
  for f in "$m.fdmprog" "$m.gcode" "$m.side.svg" "$m.steps.csv" "$m.roads/00000.svg"; do
    [[ -s "o/$f" ]] && passes=$((passes + 1)) || { echo "FAIL: o/$f missing"; failures=$((failures + 1)); }
  done
done
expect 0 "plan a part read from a pipe" -- bash -c "cat b.stl | '$fdmctl' plan /dev/stdin --method local --out piped --quiet"
contains "files written to piped"
expect 0 "plan the same part from its file" -- "$fdmctl" plan b.stl --method local --out filed --quiet
# The program names its source part by the FNV-1a hash of the bytes read: a pipe gives the same.
if python3 - piped/local.fdmprog filed/local.fdmprog b.stl <<'PY'
import struct, sys
h = 0xcbf29ce484222325
for b in open(sys.argv[3], 'rb').read():
    h = ((h ^ b) * 0x100000001b3) & 0xffffffffffffffff
key = struct.pack('<Q', h)
assert all(key in open(f, 'rb').read(4096) for f in sys.argv[1:3])
PY
then passes=$((passes + 1)); else echo "FAIL: a piped part's program lacks its fingerprint"; failures=$((failures + 1)); fi
grep -q '^;LAYER:0' o/local.gcode && passes=$((passes + 1)) || { echo "FAIL: no ;LAYER: in G-code"; failures=$((failures + 1)); }

expect 0 "the same plan again, into another folder" -- "$fdmctl" plan s.stl b.stl --out o2 --quiet \
  --no-layer-svgs
for m in uniform conventional local local-split; do
  cmp -s "o/$m.fdmprog" "o2/$m.fdmprog" && passes=$((passes + 1)) ||
    { echo "FAIL: $m.fdmprog differs between two runs"; failures=$((failures + 1)); }
done
# Replacing an existing folder: the old content goes, the new is whole.
touch o2/stale
expect 0 "plan into an existing folder" -- "$fdmctl" plan s.stl --out o2 --method local --quiet
[[ ! -e o2/stale && -s o2/local.fdmprog && ! -e o2/uniform.fdmprog ]] && passes=$((passes + 1)) ||
  { echo "FAIL: the existing folder was not replaced whole"; ls o2; failures=$((failures + 1)); }
# A failing plan leaves an existing folder as it was.
expect 65 "broken part into an existing folder" -- "$fdmctl" plan bad.stl --out o2 --quiet
[[ -s o2/local.fdmprog ]] && passes=$((passes + 1)) || { echo "FAIL: o2 was damaged"; failures=$((failures + 1)); }
ls -a | grep -q '\.partial-' && { echo "FAIL: a temporary folder was left"; ls -a; failures=$((failures + 1)); } || passes=$((passes + 1))

# Ctrl-C: the job stops at its next layer or stage, exits 130 and writes nothing; an existing
# folder stays as it was.
expect 0 "generate a part that takes seconds to plan" -- "$fdmctl" generate sphere --size 4in \
  --facets 60000 --out slow.stl
interrupt 130 "plan interrupted by Ctrl-C" 1 -- "$fdmctl" plan slow.stl --out o2
contains "cancelled"
[[ -s o2/local.fdmprog ]] && passes=$((passes + 1)) || { echo "FAIL: o2 was damaged"; failures=$((failures + 1)); }
interrupt 130 "plan interrupted into a new folder" 1 -- "$fdmctl" plan slow.stl --out o-int
[[ ! -e o-int ]] && passes=$((passes + 1)) || { echo "FAIL: an interrupted plan wrote o-int"; failures=$((failures + 1)); }
ls -a | grep -q '\.partial-' && { echo "FAIL: a temporary folder was left"; ls -a; failures=$((failures + 1)); } || passes=$((passes + 1))

# Parts placed into each other are refused, as slice refuses them, unless their union is asked.
expect 0 "generate 10mm block" -- "$fdmctl" generate block --size 10mm --out b10.stl
expect 65 "plan overlapping parts" -- "$fdmctl" plan b10.stl b10.stl --place 0mm,0mm \
  --place 6mm,0mm --out o-overlap --method local --quiet
contains "overlap: their solids share x 6.000mm .. 10.000mm"
[[ ! -e o-overlap ]] && passes=$((passes + 1)) || { echo "FAIL: a refused plan wrote o-overlap"; failures=$((failures + 1)); }
expect 0 "plan overlapping parts united" -- "$fdmctl" plan b10.stl b10.stl --place 0mm,0mm \
  --place 6mm,0mm --out o-overlap --method local --quiet --allow-overlap

expect 0 "json" -- "$fdmctl" plan s.stl --out o3 --method local --json --quiet
contains '"estimated_time_s"'
contains '"built_in_profile": true'

# With a calibration database: the profile and its active fit come from it.
expect 0 "calib init" -- "$fdmctl" calib init --db cal.sqlite
expect 0 "plan with the database" -- "$fdmctl" plan s.stl --out o4 --method local --db cal.sqlite --quiet
contains "fit defaults-p400-t12-270-70-raster-v1"
[[ "$out" != *"built-in defaults"* ]] && passes=$((passes + 1)) || { echo "FAIL: said built-in with a database"; failures=$((failures + 1)); }
expect 66 "unknown profile in the database" -- "$fdmctl" plan s.stl --out o5 --db cal.sqlite --profile nope
contains "nope"
expect 66 "missing database" -- "$fdmctl" plan s.stl --out o5 --db none.sqlite

echo "fdmctl plan: $passes passed, $failures failed"
[[ $failures -eq 0 ]]
