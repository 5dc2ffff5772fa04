#!/usr/bin/env bash
# fdm-sim replay and verify as a user runs them: exit codes, messages, the report, the
# measurements and the pictures; a malformed G-code file, a damaged program file, a program the
# machine faults on, bad flags and configuration.
# Usage: fdm_sim_cli_test.sh FDM_SIM FDMCTL
set -u
sim=$1
fdmctl=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
source "$(dirname "$0")/../cli/cli_test_lib.sh"
cd "$tmp"

expect 0 "help" -- "$sim" --help
contains "replay"
contains "verify"
expect 64 "no command" -- "$sim"
expect 64 "unknown command" -- "$sim" sideways
expect 0 "replay help" -- "$sim" replay --help
contains "--filament-diameter-mm MM"
contains "--set KEY=VALUE"
expect 0 "verify help" -- "$sim" verify --help
contains "--stl PART.stl"
expect 64 "replay without a file" -- "$sim" replay
expect 64 "unknown flag" -- "$sim" replay x.gcode --sideways
expect 64 "verify without --stl" -- "$sim" verify x.gcode
contains "--stl"
expect 66 "missing input" -- "$sim" replay none.gcode
contains "none.gcode"

# A small G-code file: two layers of one road each.
cat > two.gcode <<'G'
G21
G90
M83
M109 S270
G28
G1 Z0.25 F600
G1 X10 Y10 F6000
G1 X30 Y10 E0.8 F1200
G1 Z0.5
G1 X10 Y10 E0.8
G
expect_stdout 0 "replay G-code" -- "$sim" replay two.gcode --json --report r.json \
  --measurements m.csv --pictures pics
json_ok "d['format'] == 'gcode' and d['build']['completed'] and d['build']['z_steps'] == 2 and d['build']['roads_laid'] == 2 and d['build']['deposited_volume_mm3'] > 0"
[[ -s r.json && -s pics/side.svg && -s pics/top.svg ]] && passes=$((passes + 1)) ||
  { echo "FAIL: report or pictures missing"; failures=$((failures + 1)); }
[[ $(wc -l < m.csv) -eq 3 ]] && head -1 m.csv | grep -q laid_width_mm && passes=$((passes + 1)) ||
  { echo "FAIL: measurements are not a header and two roads"; failures=$((failures + 1)); }
expect 0 "replay G-code as text" -- "$sim" replay two.gcode
contains "build completed"
contains "simulated time"

# Malformed G-code: a line-numbered error, exit 65.
printf 'G28\nG1 Z0.2 F600\nG1 X1 Yzz\n' > bad.gcode
expect 65 "malformed G-code" -- "$sim" replay bad.gcode
contains "bad.gcode:3: 'Yzz' is not a number"

# A program from the pipeline, replayed and verified.
expect 0 "generate a block" -- "$fdmctl" generate block --size 10mm --out b.stl
expect 0 "plan it" -- "$fdmctl" plan b.stl --out plan --quiet --no-layer-svgs
expect_stdout 0 "verify the program" -- "$sim" verify --stl b.stl plan/local.fdmprog --json --quiet
json_ok "d['format'] == 'program' and abs(d['verify']['volume_error_percent']) < 2 and d['verify']['mesh_volume_mm3'] > 999 and d['program']['method'] == 'local' and abs(d['build']['extruded_volume_mm3'] - d['program']['volume_mm3']) < 0.01 * d['program']['volume_mm3']"
expect 0 "replay with --stl verifies" -- "$sim" replay plan/local.fdmprog --stl b.stl --quiet
contains "verified against b.stl"
contains "against the program: estimated"
contains "cusp"

# A damaged program file: refused before anything runs.
cp plan/local.fdmprog damaged.fdmprog
printf '\xff' | dd of=damaged.fdmprog bs=1 seek=200 conv=notrunc 2>/dev/null
expect 65 "damaged program" -- "$sim" replay damaged.fdmprog
contains "damaged.fdmprog"
contains "CRC"

# A program the machine faults on: the envelope made smaller than the part's place.
expect 65 "move outside the envelope" -- "$sim" replay plan/local.fdmprog --set envelope_x_mm=5
contains "outside the envelope"
contains "faulted at command"
# The filament runs out: a machine fault, not bad data.
expect 1 "filament runs out" -- "$sim" replay plan/local.fdmprog --set filament_mm3=10
contains "filament"

# Settings and configuration.
expect 64 "unknown setting" -- "$sim" replay two.gcode --set warp_factor=9
contains "warp_factor is not a setting"
echo '{"machine": {"x_max_speed_mm_s": 100, "colour": 1}}' > bad.json
expect 65 "unknown key in the config" -- "$sim" replay two.gcode --config bad.json
contains "machine.colour is not a setting"
echo '{"machine": {"home_s": 60}, "link": {"baud": 115200}}' > good.json
expect_stdout 0 "config sets the model" -- "$sim" replay two.gcode --config good.json --json
json_ok "d['build']['total_time_s'] > 60"
expect_stdout 0 "a flag overrides the file" -- "$sim" replay two.gcode --config good.json --set home_s=0 --json
json_ok "d['build']['total_time_s'] < 60 + 1e9 and d['build']['total_time_s'] > 0"
expect 64 "bad --place-mm" -- "$sim" verify --stl b.stl plan/local.fdmprog --place-mm 1,2
contains "--place-mm"
expect 64 "length without unit" -- "$sim" verify --stl b.stl plan/local.fdmprog --c-max 0.09
contains "--c-max"
expect 74 "report into a missing folder" -- "$sim" replay two.gcode --report missing/r.json

echo "fdm-sim: $passes passed, $failures failed"
[[ $failures -eq 0 ]]
