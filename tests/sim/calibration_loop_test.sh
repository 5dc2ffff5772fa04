#!/usr/bin/env bash
# The calibration loop through the real tools: a run's block written by `fdmctl calib program`,
# laid by the simulator (its laid widths are the measurements), measured, fitted and activated;
# then a part planned with the built-in defaults and with the calibrated database, both replayed.
# After calibration every layer thickness' mean laid width must be within 0.0005 in (0.0127 mm)
# of its mean commanded width; with the defaults at least one thickness misses by more.
# Usage: calibration_loop_test.sh FDM_SIM FDMCTL
set -u
sim=$1
fdmctl=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
source "$(dirname "$0")/../cli/cli_test_lib.sh"
cd "$tmp"
profile=p400-t12-270-70-raster

# calib program: help, usage, a missing run, an output that cannot be written.
expect 0 "init" -- "$fdmctl" calib init --db calib.sqlite
expect 0 "init a fresh database" -- "$fdmctl" calib init --db fresh.sqlite
expect 0 "program help" -- "$fdmctl" calib program --help
contains "--out FILE"
contains "fdm-sim replay --measurements"
expect 64 "program without a run" -- "$fdmctl" calib program --db calib.sqlite --out b.fdmprog
expect_stdout 0 "new run" -- "$fdmctl" calib new-run --db calib.sqlite --profile "$profile" --json
json_ok "d['run']['liquefier_c'] == 270 and d['run']['chamber_c'] == 70"
run=$(echo "$out" | python3 -c "import json,sys; print(json.load(sys.stdin)['run']['id'])")
expect 64 "program without --out" -- "$fdmctl" calib program "$run" --db calib.sqlite
contains "--out"
expect 66 "program of a missing run" -- "$fdmctl" calib program 99 --db calib.sqlite --out b.fdmprog
expect 74 "program into a missing folder" -- "$fdmctl" calib program "$run" --db calib.sqlite \
  --out missing/b.fdmprog
expect 0 "program" -- "$fdmctl" calib program "$run" --db calib.sqlite --out block.fdmprog
contains "270/70 C"

# The block on the simulator: 90 layers, three roads each, every road measured.
expect_stdout 0 "replay the block" -- "$sim" replay block.fdmprog --measurements m.csv --json
json_ok "d['build']['completed'] and d['build']['faults'] == [] and d['build']['z_steps'] == 90"
json_ok "d['build']['roads_laid'] == 270 and d['build']['roads_slowed'] == 0"
json_ok "abs(d['build']['liquefier_c'] - 270) < 2 and abs(d['build']['chamber_c'] - 70) < 2"
json_ok "sum(t['roads'] for t in d['build']['widths_by_thickness']) == 270"
json_ok "d['program']['method'].startswith('calibration block of run ')"
json_ok "len(d['build']['widths_by_thickness']) == 4"

# The simulator's measurements as a measurement sheet (commanded flow, laid width).
python3 - <<'PY' || { echo "FAIL: converting the measurements"; failures=$((failures + 1)); }
import csv
rows = list(csv.DictReader(open("m.csv")))
assert len(rows) == 270, len(rows)
with open("sheet.csv", "w") as f:
    f.write("thickness_mm,flow_mm3_per_s,width_mm,position\n")
    for r in rows:
        f.write(f"{r['thickness_mm']},{r['flow_mm3_s']},{r['laid_width_mm']},z step {r['z_step']}\n")
PY
expect 0 "measure the sheet" -- "$fdmctl" calib measure "$run" --db calib.sqlite --file sheet.csv
contains "270 measurements added"
expect_stdout 0 "fit" -- "$fdmctl" calib fit --db calib.sqlite --profile "$profile" --json
fit=$(echo "$out" | python3 -c "import json,sys; d=json.load(sys.stdin); print(d['fit']['id'])")
expect 0 "activate" -- "$fdmctl" calib activate --db calib.sqlite --fit "$fit"
contains "is now the active fit"

# A part whose roads are mostly at the thick layers, planned with the defaults and calibrated.
expect 0 "generate a part" -- "$fdmctl" generate block --size 0.5in --out part.stl
for db in fresh calib; do
  expect 0 "plan with $db" -- "$fdmctl" plan part.stl --db "$db.sqlite" --profile "$profile" \
    --method local --out "plan-$db"
  expect 0 "replay the $db plan" -- "$sim" replay "plan-$db/local.fdmprog" --report "$db.json"
done

# Per thickness: laid mean against commanded mean, both figures, and the bound.
python3 - <<'PY'
import json, sys
bound_mm = 0.0005 * 25.4
def misses(name):
    out = {}
    for t in json.load(open(name + ".json"))["build"]["widths_by_thickness"]:
        out[t["thickness_mm"]] = (t["mean_commanded_width_mm"], t["mean_laid_width_mm"], t["roads"])
    return out
default, calib = misses("fresh"), misses("calib")
print(f"{'thickness mm':>12} {'roads':>6} {'default miss in':>16} {'calibrated miss in':>19}")
for h in sorted(set(default) | set(calib)):
    d = (default[h][1] - default[h][0]) / 25.4 if h in default else float("nan")
    c = (calib[h][1] - calib[h][0]) / 25.4 if h in calib else float("nan")
    print(f"{h:>12.4f} {calib.get(h, default.get(h))[2]:>6} {d:>+16.5f} {c:>+19.5f}")
bad = [h for h, (w, laid, _) in calib.items() if not abs(laid - w) <= bound_mm]
if bad:
    print(f"FAIL: after calibration {bad} mm miss by more than 0.0005 in")
if not any(abs(laid - w) > bound_mm for w, laid, _ in default.values()):
    print("FAIL: with the defaults no thickness misses by more than 0.0005 in")
    bad.append("defaults")
sys.exit(1 if bad else 0)
PY
exit_is 0 $? "laid widths within 0.0005 in after calibration" ""

echo "calibration loop: $passes passed, $failures failed"
[[ $failures -eq 0 ]]
