#!/usr/bin/env bash
# fdmctl as a user runs it: exit codes, messages and output. Usage: fdmctl_cli_test.sh FDMCTL [MODELS]
set -u
fdmctl=$1
models=${2:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

source "$(dirname "$0")/cli_test_lib.sh"

expect 0 "top-level help" -- "$fdmctl" --help
contains "info PART.stl"
expect 64 "no command" -- "$fdmctl"
expect 64 "unknown command" -- "$fdmctl" frobnicate
contains "unknown command 'frobnicate'"
expect 0 "info help" -- "$fdmctl" info --help
contains "--repair"
expect 64 "info without files" -- "$fdmctl" info
expect 64 "unknown option" -- "$fdmctl" info --bogus x.stl
contains "unknown option '--bogus'"
expect 66 "missing file" -- "$fdmctl" info "$tmp/none.stl"
contains "$tmp/none.stl"
contains "No such file"

expect 0 "generate sphere" -- "$fdmctl" generate sphere --facets 2000 --size 1in --out "$tmp/s.stl"
expect 0 "info sphere" -- "$fdmctl" info "$tmp/s.stl"
contains "watertight yes"
contains "binary STL"
expect 0 "info sphere in inches" -- "$fdmctl" info --units in "$tmp/s.stl"
contains " in3"
expect 64 "bad unit" -- "$fdmctl" info --units furlong "$tmp/s.stl"
contains "unknown length unit 'furlong'"
expect 64 "tolerance without unit" -- "$fdmctl" info --weld-tolerance 0.01 "$tmp/s.stl"
contains "has no unit"

expect 0 "generate holes" -- "$fdmctl" generate sphere-with-holes --out "$tmp/h.stl" --ascii
expect 0 "info holes" -- "$fdmctl" info "$tmp/h.stl"
contains "9 open"
contains "watertight no"
expect 0 "repair holes" -- "$fdmctl" info --repair "$tmp/h.stl"
contains "3 holes closed"
contains "watertight yes"

expect 0 "json" -- "$fdmctl" info --json --repair "$tmp/h.stl" "$tmp/s.stl"
if echo "$out" | python3 -c 'import json,sys; d=json.load(sys.stdin); assert len(d["parts"])==2; assert d["parts"][0]["watertight"]; assert d["parts"][1]["shells"][0]["volume_mm3"] > 0' ; then
  passes=$((passes + 1))
else
  echo "FAIL: --json output is not the expected JSON"; failures=$((failures + 1))
fi

expect 0 "generate hollow box" -- "$fdmctl" generate hollow-box --out "$tmp/hb.stl"
expect 0 "info hollow box" -- "$fdmctl" info "$tmp/hb.stl"
contains "void"
contains "inside #0"

head -c 500 "$tmp/s.stl" > "$tmp/truncated.stl"
expect 65 "truncated binary" -- "$fdmctl" info "$tmp/truncated.stl"
contains "truncated"
expect 64 "unknown shape" -- "$fdmctl" generate banana --out "$tmp/b.stl"
contains "unknown shape 'banana'"
expect 74 "unwritable output" -- "$fdmctl" generate block --out /nonexistent/dir/b.stl

# Slicing: the two-part build, all methods, files written.
expect 0 "generate block" -- "$fdmctl" generate block --size 1in --out "$tmp/blk.stl"
expect 0 "slice all" -- "$fdmctl" slice "$tmp/s.stl" "$tmp/blk.stl" --out "$tmp/out"
contains "uniform"
contains "conventional"
contains "local adaptive deposits"
for f in local.ssl local.cli local.bin.cli local.side.svg uniform.ssl conventional.ssl; do
  if [[ -s "$tmp/out/$f" ]]; then passes=$((passes + 1)); else
    echo "FAIL: slice did not write $f"; failures=$((failures + 1)); fi
done
if [[ $(head -1 "$tmp/out/local.ssl") == "Slice V0" ]]; then passes=$((passes + 1)); else
  echo "FAIL: local.ssl does not start with 'Slice V0'"; failures=$((failures + 1)); fi
expect 0 "slice json" -- "$fdmctl" slice "$tmp/blk.stl" --method local --json
if echo "$out" | python3 -c 'import json,sys; d=json.load(sys.stdin); m=d["methods"][0]; assert m["method"]=="local"; assert all(r["alpha"]==2 for r in m["regions_detail"])'; then
  passes=$((passes + 1))
else
  echo "FAIL: slice --json of a block is not all alpha 2"; failures=$((failures + 1))
fi
expect 0 "slice explain" -- "$fdmctl" slice "$tmp/blk.stl" --method local --explain
contains "direct test, certain"
contains "alpha 2"
expect 64 "slice bad method" -- "$fdmctl" slice "$tmp/blk.stl" --method fast
contains "unknown slicing method 'fast'"
expect 64 "slice length without unit" -- "$fdmctl" slice "$tmp/blk.stl" --l-max 0.03
contains "has no unit"
expect 64 "slice impossible thickness" -- "$fdmctl" slice "$tmp/blk.stl" --thicknesses 0.007in
contains "does not divide L_max"
expect 64 "slice place count" -- "$fdmctl" slice "$tmp/blk.stl" "$tmp/s.stl" --place 0in,0in
contains "once per part"
expect 0 "slice placed" -- "$fdmctl" slice "$tmp/blk.stl" "$tmp/s.stl" --place 0in,0in --place 2in,0.5in,0in --method local --json
sphere_min_x=$("$fdmctl" info --json "$tmp/s.stl" | python3 -c 'import json,sys; print(json.load(sys.stdin)["parts"][0]["shells"][0]["bounds_mm"]["min"][0])')
if echo "$out" | python3 -c 'import json,sys; d=json.load(sys.stdin); assert abs(d["parts"][1]["offset_mm"][0] + float(sys.argv[1]) - 50.8) < 1e-5' "$sphere_min_x"; then
  passes=$((passes + 1))
else
  echo "FAIL: --place offsets not applied"; failures=$((failures + 1))
fi
expect 65 "slice outside envelope" -- "$fdmctl" slice "$tmp/blk.stl" --place 9.5in,0in
contains "outside the envelope"
expect 65 "slice malformed" -- "$fdmctl" slice "$tmp/truncated.stl"
expect 66 "slice missing" -- "$fdmctl" slice "$tmp/none.stl"

# Parts come out the size they were drawn, one solid per file, overlaps refused by name.
expect 0 "generate 2mm cube" -- "$fdmctl" generate block --size 2mm --out "$tmp/cube2.stl"
expect_stdout 0 "slice 2mm cube json" -- "$fdmctl" slice "$tmp/cube2.stl" --method local --json
json_ok 'abs(d["methods"][0]["parts"][0]["built_height_mm"] - 2.0) <= 0.0635'
expect 0 "slice part table" -- "$fdmctl" slice "$tmp/cube2.stl" --method all
contains "mesh volume"
contains "deposited"
expect 0 "generate 10mm block" -- "$fdmctl" generate block --size 10mm --out "$tmp/b10.stl"
expect 65 "slice overlapping parts" -- "$fdmctl" slice "$tmp/b10.stl" "$tmp/b10.stl" \
  --place 0mm,0mm --place 6mm,0mm
contains "overlap: their solids share x 6.000mm .. 10.000mm"
contains "$tmp/b10.stl"
expect_stdout 0 "slice overlapping parts united" -- "$fdmctl" slice "$tmp/b10.stl" "$tmp/b10.stl" \
  --place 0mm,0mm --place 6mm,0mm --allow-overlap --method local --json
json_ok 'abs(sum(p["deposited_volume_mm3"] for p in d["methods"][0]["parts"]) - 1600) < 16'
expect 65 "slice floating part" -- "$fdmctl" slice "$tmp/b10.stl" --place 0mm,0mm,5mm
contains "above the platform"
expect 0 "generate block in metres" -- "$fdmctl" generate block --size 10mm --out "$tmp/b10.stl"
expect_stdout 0 "info in metres, scaled" -- "$fdmctl" info --units m --scale 0.001 --json \
  "$tmp/b10.stl"
json_ok 'True'
expect 0 "info scaled" -- "$fdmctl" info --scale 2 "$tmp/b10.stl"
contains "20.0000 x 20.0000 x 20.0000 mm"
expect 64 "info bad scale" -- "$fdmctl" info --scale -1 "$tmp/b10.stl"
contains "not a scale factor"
expect 65 "slice scaled past the envelope" -- "$fdmctl" slice --scale 30 "$tmp/b10.stl"
contains "outside the envelope"

if [[ -n "$models" && -d "$models" ]]; then
  expect 65 "shared empty file" -- "$fdmctl" info "$models/broken/empty.stl"
  contains "file is empty"
  expect 0 "shared gearwheel" -- "$fdmctl" info "$models/objects/gearwheel.bin.stl"
  contains "watertight yes"
else
  echo "shared models absent: skipping their checks"
fi

echo "fdmctl cli: $passes passed, $failures failed"
[[ $failures -eq 0 ]]
