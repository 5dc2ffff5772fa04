#!/usr/bin/env bash
# fdmctl calib as an operator runs it: a whole calibration (new run, measurements, fit, activate,
# show, history, export, import into a fresh database) and the error cases, with exit codes and
# messages. Usage: calib_cli_test.sh FDMCTL
set -u
fdmctl=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
unset FDM_CALIB_DB
export USER=tester

source "$(dirname "$0")/../cli/cli_test_lib.sh"
lacks() {
  if [[ "$out" == *"$1"* ]]; then
    echo "FAIL: output has '$1':"; echo "$out" | head -30; failures=$((failures + 1))
  else
    passes=$((passes + 1))
  fi
}
json_check() {  # json_check DESCRIPTION PYTHON-EXPRESSION-ON-d
  if echo "$out" | python3 -c "import json,sys; d=json.load(sys.stdin); assert $2, d" >/dev/null 2>&1; then
    passes=$((passes + 1))
  else
    echo "FAIL: $1"; echo "$out" | head -30; failures=$((failures + 1))
  fi
}

db=$tmp/calib.sqlite
c() { "$fdmctl" calib "$@" --db "$db"; }
profile=p400-t12-270-70-raster

expect 0 "calib help" -- "$fdmctl" calib --help
contains "new-run"
expect 0 "fdmctl help names calib" -- "$fdmctl" --help
contains "calib COMMAND"
expect 64 "unknown calib command" -- "$fdmctl" calib frobnicate
contains "unknown command 'frobnicate'"
expect 66 "show before the database exists" -- c show --profile $profile
contains "no such calibration database"
[[ ! -e "$db" ]] && passes=$((passes + 1)) || { echo "FAIL: a read created the database"; failures=$((failures + 1)); }

expect 0 "init" -- c init
contains "schema version 4"
expect 0 "profiles" -- c profiles
contains "$profile"
contains "active fit 1 (continuous, default"
expect 0 "show the defaults" -- c show --profile $profile
contains "DEFAULTS, not measurements"
contains "step +0.00000in"

# A 290/50 raster profile, the thesis' best setting.
expect 0 "add profile" -- c profiles --add p400-t12-290-50-raster --liquefier 290 --chamber 50 --style raster
contains "profile p400-t12-290-50-raster added"
expect 64 "profile above the machine's liquefier limit" -- c profiles --add hot --liquefier 320 --chamber 50 --style raster
contains "liquefier temperature 320 C is out of range"
expect 64 "profile with a bare speed" -- c profiles --add slow --liquefier 280 --chamber 50 --style raster --speed 0.5
contains "needs a unit per second"

expect 0 "new run" -- c new-run --profile p400-t12-290-50-raster --flow adjusted --operator justin --notes "block e"
contains "parameter set  290/50-raster-adjusted"
contains "90 layers"
contains "1     0.0050in   36"
contains "4     0.0150in   12      0.5400in   0.7200in"
run=$(echo "$out" | sed -n 's/^run \([0-9]*\) .*/\1/p')
[[ -n "$run" ]] && passes=$((passes + 1)) || { echo "FAIL: no run id in: $out"; failures=$((failures + 1)); }

expect 0 "new run json" -- c new-run --profile p400-t12-290-50-raster --json
json_check "plan has 36/24/18/12 layers" \
  "[b['layers'] for b in d['plan']['bands']] == [36, 24, 18, 12] and len(d['plan']['layers']) == 90 and abs(d['plan']['size_z_mm'] - 18.288) < 1e-9"

# Measurements: about what a stadium road with a slightly wider spread gives, in both units.
n=0
for h in 0.005 0.0075 0.010 0.015; do
  for w in 0.015 0.020 0.026 0.032; do
    q=$(python3 -c "h=$h*25.4; w=$w*25.4; print('%.4f' % (20.32*(w*h-0.2146*h*h)*(0.96+0.4*h)))")
    wm=$(python3 -c "print('%.5f' % ($w + 0.0002*(($n % 3) - 1)))")
    expect 0 "measure $h $w" -- c measure --run "$run" --thickness "${h}in" --flow "${q}mm3/s" --width "${wm}in" --position "north face" --operator kim
    n=$((n + 1))
  done
done
expect 0 "measure in mm with z and quality" -- c measure --run "$run" --thickness 0.127mm --flow 1.1mm3/s --width 0.43mm --z 0.05in --quality "slight curl" --units mm
contains "width 0.4300mm"

# Errors on measure: exit codes and messages, nothing written.
expect 64 "measure without unit" -- c measure --run "$run" --thickness 0.005 --flow 1mm3/s --width 0.014in
contains "has no unit"
expect 64 "flow without unit" -- c measure --run "$run" --thickness 0.005in --flow 1 --width 0.014in
contains "flow rate '1' has no unit"
expect 64 "thickness not in the block" -- c measure --run "$run" --thickness 0.006in --flow 1mm3/s --width 0.014in
contains "not a layer of the calibration block"
expect 64 "negative width" -- c measure --run "$run" --thickness 0.005in --flow 1mm3/s --width -0.014in
contains "road width"
expect 66 "unknown run" -- c measure --run 999 --thickness 0.005in --flow 1mm3/s --width 0.014in
contains "no calibration run 999"
expect 64 "missing flag" -- c measure --run "$run" --thickness 0.005in --width 0.014in
contains "--flow is required"
expect 0 "run shows its measurements" -- c show --run "$run"
contains "17"
contains "slight curl"
expect 0 "run json" -- c show --run "$run" --json
json_check "17 measurements" "len(d['measurements']) == 17"

# Fit, then activate.
expect 0 "fit continuous" -- c fit --profile p400-t12-290-50-raster --operator justin
contains "continuous, fit, not active"
contains "rms resid."
contains "width step between adjacent thicknesses at equal flow"
contains "0.0050in -> 0.0075in  step +0.00000in"
fit=$(echo "$out" | sed -n 's/^fit \([0-9]*\) of profile.*/\1/p')
expect 0 "fit piecewise, json" -- c fit --profile p400-t12-290-50-raster --model piecewise_log --json
json_check "piecewise steps are not zero" \
  "d['fit']['model'] == 'piecewise_log' and len(d['steps']) == 3 and max(s['max_abs_step_mm'] for s in d['steps']) > 1e-3 and not d['fit']['active']"
expect 64 "bad model" -- c fit --profile p400-t12-290-50-raster --model cubic
contains "unknown flow model 'cubic'"
expect 66 "fit unknown profile" -- c fit --profile nope
contains "no profile named 'nope'"
expect 0 "before activation the profile has no active fit" -- c profiles
contains "no active fit"
expect 0 "activate" -- c activate --fit "$fit" --operator justin
contains "is now the active fit of profile p400-t12-290-50-raster"
expect 0 "activate again" -- c activate --fit "$fit"
contains "nothing changed"
expect 66 "activate unknown fit" -- c activate --fit 4242
expect 0 "show profile" -- c show --profile p400-t12-290-50-raster --units mm
contains "active fit $fit"
contains "ACTIVE"
contains "290/50-raster-adjusted"
expect 0 "show fit json" -- c show --fit "$fit" --json
json_check "active continuous fit with 4 curves" \
  "d['fit']['active'] and d['fit']['model'] == 'continuous' and len(d['fit']['curves']) == 4 and all(abs(s['max_abs_step_mm']) < 1e-9 for s in d['steps'])"
expect 0 "new run uses the active curves for its plan" -- c new-run --profile p400-t12-290-50-raster --units mm
contains "mm3/s"

expect 0 "history" -- c history --profile p400-t12-290-50-raster --limit 5
contains "activate"
contains "justin"
expect 0 "history json" -- c history --json --limit 1000
json_check "history lists every change" \
  "[e['action'] for e in d['history']].count('add-measurements') == 17 and d['history'][-1]['action'] == 'create-database' and d['history'][-2]['action'] == 'create-profile'"

# Export, import into a fresh database, compare.
expect 0 "export json" -- c export --profile p400-t12-290-50-raster --out "$tmp/e.json"
expect 0 "export csv" -- c export --profile p400-t12-290-50-raster --out "$tmp/e.csv"
head -1 "$tmp/e.csv" | grep -q '^# fdm calibration export' && passes=$((passes + 1)) || { echo "FAIL: csv header"; failures=$((failures + 1)); }
for fmt in json csv; do
  fresh=$tmp/fresh-$fmt.sqlite
  expect 0 "import $fmt into a fresh db" -- "$fdmctl" calib import "$tmp/e.$fmt" --db "$fresh"
  contains "profile p400-t12-290-50-raster (new)"
  contains "3 runs added"
  contains "17 measurements"
  contains "2 fits added"
  expect 0 "import $fmt again" -- "$fdmctl" calib import "$tmp/e.$fmt" --db "$fresh" --json
  json_check "second import adds nothing" "d['runs_added'] == 0 and d['runs_skipped'] == 3 and d['fits_added'] == 0"
  expect 0 "imported fit $fmt" -- "$fdmctl" calib show --profile p400-t12-290-50-raster --db "$fresh" --json
  json_check "imported fits are not active" "d['active_fit'] is None and len(d['fits']) == 2"
done
expect 0 "re-export from the csv copy" -- "$fdmctl" calib export --profile p400-t12-290-50-raster --db "$tmp/fresh-csv.sqlite" --format csv
diff <(grep -v '^#' "$tmp/e.csv" | sed 's/,yes,/,no,/') <(echo "$out" | grep -v '^#') >/dev/null \
  && passes=$((passes + 1)) || { echo "FAIL: csv export of the imported copy differs"; failures=$((failures + 1)); }

# Import errors.
printf 'format,fdm-calib,1\nmachine,fdm1600,x,254,254\n' > "$tmp/bad.csv"
expect 65 "malformed csv" -- "$fdmctl" calib import "$tmp/bad.csv" --db "$tmp/fresh-json.sqlite"
contains "bad.csv: line 2: machine needs 8 fields, has 5"
printf '{"format": "fdm-calib", "version": 1, "machine": [}' > "$tmp/bad.json"
expect 65 "malformed json" -- "$fdmctl" calib import "$tmp/bad.json" --db "$tmp/fresh-json.sqlite"
contains "bad.json: line 1, column"
expect 66 "missing import file" -- "$fdmctl" calib import "$tmp/none.json" --db "$tmp/fresh-json.sqlite"
sed 's/"max_liquefier_c": 300/"max_liquefier_c": 310/' "$tmp/e.json" > "$tmp/conflict.json"
expect 65 "conflicting machine" -- "$fdmctl" calib import "$tmp/conflict.json" --db "$tmp/fresh-json.sqlite"
contains "differs from the database's (maximum liquefier temperature)"
expect 64 "export unknown format" -- c export --profile $profile --format xml
contains "unknown format 'xml'"
expect 74 "export to an unwritable place" -- c export --profile $profile --out "$tmp/no/such/dir/e.json"

# The environment variable names the database.
expect 0 "FDM_CALIB_DB" -- env FDM_CALIB_DB="$db" "$fdmctl" calib show --run "$run" --json
json_check "same database through the environment" "d['run']['id'] == $run"
echo "garbage that is not sqlite, long enough to fill a header, padding padding padding" > "$tmp/junk.sqlite"
expect 65 "not a database" -- "$fdmctl" calib profiles --db "$tmp/junk.sqlite"

echo "calib cli: $passes passed, $failures failed"
[[ $failures -eq 0 ]]
