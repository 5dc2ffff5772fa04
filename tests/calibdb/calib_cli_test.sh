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
contains "no measurements at both thicknesses: no step to state"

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
  for w in 0.016 0.020 0.026 0.032; do
    q=$(python3 -c "h=$h*25.4; w=$w*25.4; print('%.4f' % (20.32*(w*h-0.2146*h*h)*(0.96+0.4*h)))")
    wm=$(python3 -c "print('%.5f' % ($w + 0.0002*(($n % 3) - 1)))")
    expect 0 "measure $h $w" -- c measure --run "$run" --thickness "${h}in" --flow "${q}mm3/s" --width "${wm}in" --position "north face" --operator kim
    n=$((n + 1))
  done
done
expect 0 "measure in mm with z and quality" -- c measure --run "$run" --thickness 0.127mm --flow 1.1mm3/s --width 0.43mm --z 0.05in --quality "slight curl" --units mm
contains "width 0.4300mm"
cp "$db" "$db.copy"  # a side measurement that the counts below do not include
expect 0 "measure with a metric thickness near a block layer" -- "$fdmctl" calib measure --db "$db.copy" --run "$run" --thickness 0.13mm --flow 1.1mm3/s --width 0.43mm --units mm
contains "0.1270mm layer (0.130000mm, as typed)"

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
contains "width step between adjacent thicknesses at equal commanded width"
contains "residual (in)"
lacks "FLAGGED"
fit=$(echo "$out" | sed -n 's/^fit \([0-9]*\) of profile.*/\1/p')
expect 0 "fit piecewise, json" -- c fit --profile p400-t12-290-50-raster --model piecewise_log --json
json_check "piecewise steps are measured" \
  "d['fit']['model'] == 'piecewise_log' and len(d['steps']) == 3 and all(s['measured'] and abs(s['step_mm']) < 0.02 for s in d['steps']) and not d['fit']['active']"
expect 64 "segments with the continuous model" -- c fit --profile p400-t12-290-50-raster --segments 2
contains "--segments applies to --model piecewise_log only"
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
json_check "active continuous fit with 4 curves and its residuals" \
  "d['fit']['active'] and d['fit']['model'] == 'continuous' and len(d['fit']['curves']) == 4 and len(d['residuals']['measurements']) == 17 and d['residuals']['flagged'] == []"
expect 0 "new run uses the active curves for its plan" -- c new-run --profile p400-t12-290-50-raster --units mm
contains "mm3/s"

expect 0 "history" -- c history --profile p400-t12-290-50-raster --limit 5
contains "activate"
contains "justin"
lacks "_mm"
expect 0 "history in millimetres" -- c history --profile p400-t12-290-50-raster --units mm --limit 20
contains "rms_residual "
contains "mm  "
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

# Another program's SQLite database is refused before anything touches it.
py_sqlite() { python3 -c "import sqlite3,sys; c=sqlite3.connect(sys.argv[1]); c.executescript(sys.argv[2]); c.commit(); c.close()" "$@"; }
py_query() { python3 -c "import sqlite3,sys; c=sqlite3.connect(sys.argv[1]); print(c.execute(sys.argv[2]).fetchone()[0])" "$@"; }
py_sqlite "$tmp/o.db" "create table users(id)"
sum_before=$(sha256sum "$tmp/o.db")
for cmd in "show --profile $profile" "init" "new-run --profile $profile" "history"; do
  expect 65 "another program's database: $cmd" -- "$fdmctl" calib $cmd --db "$tmp/o.db"
  contains "$tmp/o.db: not an fdmd calibration database: it is another program's SQLite database"
  contains "users"
done
[[ "$(sha256sum "$tmp/o.db")" == "$sum_before" && ! -e "$tmp/o.db-wal" ]] && passes=$((passes + 1)) || { echo "FAIL: the other program's database changed"; failures=$((failures + 1)); }
[[ "$(py_query "$tmp/o.db" "pragma journal_mode")" == "delete" ]] && passes=$((passes + 1)) || { echo "FAIL: the other program's database left rollback mode"; failures=$((failures + 1)); }

# Only init (and import) create a database; readers leave an empty file alone.
: > "$tmp/empty.sqlite"
py_sqlite "$tmp/blank.sqlite" "create table t(x); drop table t"
blank_sum=$(sha256sum "$tmp/blank.sqlite")
for f in empty blank; do
  for cmd in "show --profile $profile" "history" "export --profile $profile" "profiles" "new-run --profile $profile"; do
    expect 66 "$cmd on an $f file" -- "$fdmctl" calib $cmd --db "$tmp/$f.sqlite"
    contains "an empty file, not a calibration database yet"
    contains "fdmctl calib init"
  done
done
py_sqlite "$tmp/other-app.sqlite" "pragma application_id = 1234"
other_sum=$(sha256sum "$tmp/other-app.sqlite")
expect 65 "show on an empty database of another application" -- "$fdmctl" calib show --profile $profile --db "$tmp/other-app.sqlite"
contains "application id 0x000004d2"
expect 65 "init on an empty database of another application" -- "$fdmctl" calib init --db "$tmp/other-app.sqlite"
[[ "$(sha256sum "$tmp/other-app.sqlite")" == "$other_sum" ]] && passes=$((passes + 1)) || { echo "FAIL: the other application's empty database changed"; failures=$((failures + 1)); }
[[ ! -s "$tmp/empty.sqlite" && "$(sha256sum "$tmp/blank.sqlite")" == "$blank_sum" ]] && passes=$((passes + 1)) || { echo "FAIL: a read wrote to an empty file"; failures=$((failures + 1)); }
expect 0 "init takes an empty file" -- "$fdmctl" calib init --db "$tmp/empty.sqlite"
expect 0 "and it works" -- "$fdmctl" calib new-run --profile $profile --db "$tmp/empty.sqlite"

# A value below the physical floor is refused and says the floor.
expect 64 "denormal width" -- c measure --run "$run" --thickness 0.005in --flow 1mm3/s --width 1e-320mm
contains "road width 1e-320 mm is below the physical floor of 0.05 mm"
expect 64 "tiny flow" -- c measure --run "$run" --thickness 0.005in --flow 1e-9mm3/s --width 0.014in
contains "below the physical floor of 0.001 mm3/s"

# Withdrawing a measurement: kept, shown, left out of fits, carried by export and import.
expect 0 "a bad measurement" -- c measure --run "$run" --thickness 0.005in --flow 1.2mm3/s --width 0.05in --json
bad=$(echo "$out" | python3 -c "import json,sys; print(json.load(sys.stdin)['measurement_id'])")
expect 0 "fit with it" -- c fit --profile p400-t12-290-50-raster --json
points_with=$(echo "$out" | python3 -c "import json,sys; print(json.load(sys.stdin)['fit']['points'])")
expect 64 "withdraw without a reason" -- c withdraw --measurement "$bad"
contains "--reason is required"
expect 66 "withdraw an unknown measurement" -- c withdraw --measurement 99999 --reason typo
contains "no measurement 99999"
expect 0 "withdraw" -- c withdraw --measurement "$bad" --reason "caliper on the wrong road" --operator kim
contains "measurement $bad withdrawn"
expect 0 "withdraw again" -- c withdraw --measurement "$bad" --reason again
contains "already is withdrawn; nothing changed"
expect 0 "the run shows the withdrawal" -- c show --run "$run"
contains "WITHDRAWN"
contains "caliper on the wrong road"
expect 0 "fit without it" -- c fit --profile p400-t12-290-50-raster --json
json_check "the withdrawn measurement is left out" "d['fit']['points'] == $points_with - 1"
expect 0 "history shows the withdrawal" -- c history --limit 3
contains "withdraw-measurement"
expect 0 "export with the withdrawal" -- c export --profile p400-t12-290-50-raster --out "$tmp/w.csv"
grep -q '^withdrawal,.*caliper on the wrong road' "$tmp/w.csv" && passes=$((passes + 1)) || { echo "FAIL: no withdrawal line in the export"; failures=$((failures + 1)); }
expect 0 "import with the withdrawal" -- "$fdmctl" calib import "$tmp/w.csv" --db "$tmp/fresh-json.sqlite" --json
json_check "the withdrawal is added to the present run" "d['withdrawals_added'] == 1"

# An outlier is flagged and named, and left out when asked; impossible widths are refused.
expect 0 "a mistyped width" -- c measure --run "$run" --thickness 0.010in --flow 2.6mm3/s --width 0.0405in --json
typo=$(echo "$out" | python3 -c "import json,sys; print(json.load(sys.stdin)['measurement_id'])")
expect 0 "fit flags it" -- c fit --profile p400-t12-290-50-raster
contains "FLAGGED"
contains "flagged as outliers: measurements $typo"
expect 0 "fit --exclude-flagged leaves it out" -- c fit --profile p400-t12-290-50-raster --exclude-flagged --json
json_check "the flagged measurement is left out" "d['fit']['left_out'] == [$typo] if 'left_out' in d['fit'] else d['residuals']['left_out'] == [$typo]"
expect 64 "a width narrower than the tip" -- c measure --run "$run" --thickness 0.005in --flow 1mm3/s --width 0.010in
contains "narrower than nozzle 't12''s bore"
expect 64 "a width beyond the physical bound" -- c measure --run "$run" --thickness 0.010in --flow 2mm3/s --width 0.2in
contains "wider than 3 times"
expect 0 "a metric thickness near a layer is that layer" -- c measure --run "$run" --thickness 0.19mm --flow 2mm3/s --width 0.02in
contains "0.0075in layer"
expect 64 "a thickness near no layer gets a suggestion" -- c measure --run "$run" --thickness 0.14mm --flow 2mm3/s --width 0.02in
contains "did you mean 0.1270mm (0.0050in)?"
c withdraw --measurement "$typo" --reason "typed 0.0405 for 0.0205" >/dev/null

# A byte-order mark at the start of an imported file is accepted, in both formats.
for fmt in json csv; do
  printf '\xef\xbb\xbf' | cat - "$tmp/e.$fmt" > "$tmp/bom.$fmt"
  expect 0 "import $fmt with a byte-order mark" -- "$fdmctl" calib import "$tmp/bom.$fmt" --db "$tmp/bom-$fmt.sqlite"
  contains "3 runs added"
done

# Exit codes by meaning.
expect 66 "import a directory" -- "$fdmctl" calib import "$tmp" --db "$tmp/fresh-json.sqlite"
contains "directory"
expect 66 "a directory as the database" -- "$fdmctl" calib show --profile $profile --db "$tmp"

# Reference data: listed with the profiles; materials can be added.
expect 0 "add a material" -- c materials --add petg --description "a copolyester"
contains "material petg added"
expect 0 "profiles list machines, materials and nozzles" -- c profiles
contains "machines:"
contains "fdm1600"
contains "petg"
contains "nozzles:"
expect 64 "a material twice" -- c materials --add petg
contains "a material named 'petg' exists"

# Readers of another user: nothing created that the owner cannot use, and a folder the reader
# cannot write is readable.
if [[ $(id -u) -eq 0 ]] && command -v setpriv >/dev/null; then
  as() { local u=$1; shift; setpriv --reuid="$u" --regid="$u" --clear-groups "$@"; }
  shared=$tmp/shared; mkdir -m 1777 "$shared"
  chmod 755 "$tmp"
  as 4242 "$fdmctl" calib init --db "$shared/c.sqlite" >/dev/null
  expect 0 "another user's show" -- as 4343 "$fdmctl" calib show --profile $profile --db "$shared/c.sqlite"
  rm -f "$shared/c.sqlite-wal" "$shared/c.sqlite-shm"  # as a database last written without them
  expect 0 "another user's show without -wal and -shm" -- as 4343 "$fdmctl" calib show --profile $profile --db "$shared/c.sqlite"
  [[ -z "$(find "$shared" -user 4343)" ]] && passes=$((passes + 1)) || { echo "FAIL: the reader created files: $(find "$shared" -user 4343)"; failures=$((failures + 1)); }
  expect 0 "the owner still writes" -- as 4242 "$fdmctl" calib new-run --profile $profile --db "$shared/c.sqlite"
  ro=$tmp/ro; mkdir -m 755 "$ro"; cp "$db" "$ro/c.sqlite"
  for cmd in "show --profile $profile" "history" "export --profile $profile" "profiles"; do
    expect 0 "$cmd in a read-only folder" -- as 4343 "$fdmctl" calib $cmd --db "$ro/c.sqlite"
  done
  expect 74 "a write in a read-only folder" -- as 4343 "$fdmctl" calib new-run --profile $profile --db "$ro/c.sqlite"
fi

# The whole procedure with a sheet: plan, new run, blank sheet, filled in (one width mistyped),
# measured as one batch, fitted with the outlier flagged and left out, activated, exported and
# imported.
wdb=$tmp/walk.sqlite
w() { "$fdmctl" calib "$@" --db "$wdb"; }
expect 0 "walk: init" -- w init
expect 0 "walk: plan records nothing" -- w plan --profile $profile
contains "no run recorded"
contains "command flow (in3/s)"
contains "1     0.0050in        0.0300in"
expect 0 "walk: plan json" -- w plan --profile $profile --json --units mm
json_check "plan has three roads a band" "len(d['roads']) == 12 and sorted(set(round(r['road_width_mm'] / 25.4, 3) for r in d['roads'])) == [0.016, 0.022, 0.03]"
expect 0 "walk: still no run" -- w show --profile $profile --json
json_check "plan recorded no run" "d['runs'] == []"
expect 0 "walk: new run" -- w new-run --profile $profile
contains "roads to build and measure in each band"
wrun=$(echo "$out" | sed -n 's/^run \([0-9]*\) .*/\1/p')
expect 0 "walk: blank sheet" -- w sheet "$wrun" --units mm
contains "thickness_mm,flow_mm3_per_s,width_mm,z_mm,position,quality"
echo "$out" > "$tmp/sheet.csv"
expect 65 "walk: an unfilled sheet" -- w measure "$wrun" --file "$tmp/sheet.csv"
contains "line 4: width is empty"
python3 - "$tmp/sheet.csv" "$tmp/filled.csv" "$tmp/badsheet.csv" <<'PY'
import sys
src, good, bad = sys.argv[1:]
lines = open(src).read().splitlines()
out = []
n = 0
for l in lines:
    if l.startswith('#') or l.startswith('thickness'):
        out.append(l); continue
    f = l.split(',')
    h, q = float(f[0]), float(f[1])
    wmm = (q / (h * 20.32) * (0.97 + 0.3 * h) + 0.2146 * h) + 0.002 * ((n % 3) - 1)
    if n == 7: wmm *= 2.2   # one width mistyped
    f[2] = '%.4f' % wmm
    out.append(','.join(f)); n += 1
open(good, 'w').write('\ufeff' + '\n'.join(out) + '\n')
b = list(out)
f = b[4].split(','); f[2] = '0.5x'; b[4] = ','.join(f)
f = b[9].split(','); f[0] = '0.3'; b[9] = ','.join(f)
open(bad, 'w').write('\n'.join(b) + '\n')
PY
expect 65 "walk: a bad sheet names its lines" -- w measure "$wrun" --file "$tmp/badsheet.csv"
contains "badsheet.csv: line 5: width '0.5x' is not a number"
contains "badsheet.csv: line 10: layer thickness 0.3mm"
contains "nothing was added"
expect 0 "walk: nothing of the bad sheet was added" -- w show --run "$wrun" --json
json_check "no measurements yet" "d['measurements'] == []"
expect 0 "walk: measure the sheet" -- w measure "$wrun" --file "$tmp/filled.csv"
contains "12 measurements added to run $wrun"
expect 0 "walk: fit flags the mistyped width" -- w fit --profile $profile --json
json_check "one outlier flagged" "len(d['residuals']['flagged']) == 1 and d['residuals']['left_out'] == []"
flagged=$(echo "$out" | python3 -c "import json,sys; print(json.load(sys.stdin)['residuals']['flagged'][0])")
rms_with=$(echo "$out" | python3 -c "import json,sys; print(json.load(sys.stdin)['fit']['rms_residual_mm'])")
expect 0 "walk: fit --exclude-flagged" -- w fit --profile $profile --exclude-flagged
contains "FLAGGED, left out"
contains "left out as outliers (modified z-score above 3.5): measurements $flagged"
wfit=$(echo "$out" | sed -n 's/^fit \([0-9]*\) of profile.*/\1/p')
expect 0 "walk: the refit is closer" -- w show --fit "$wfit" --json
json_check "rms drops without the outlier" "d['fit']['rms_residual_mm'] < $rms_with / 3 and d['fit']['points'] == 11"
expect 0 "walk: activate warns what the profile loses" -- w activate --fit "$wfit"
contains "warning: the valid roads at 0.0050in shrink from 0.012000in to 0.040000in (fit 1)"
expect 0 "walk: fits and their rms under headers" -- w show --profile $profile
contains "rms resid. (in)"
contains "thickness (in)  valid widths (in)"
expect 0 "walk: history has a header" -- w history --limit 2
contains "entity  details"
contains "rms_residual 0.0"
lacks "rms_residual_mm"
expect 0 "walk: ask the model for a flow" -- w flow --profile $profile --thickness 0.010in --width 0.022in
contains "0.02200in road at 0.0100in layer: flow"
contains "from the 0.0100in layer curve of fit $wfit"
contains "valid for roads"
expect 0 "walk: and back" -- w flow --profile $profile --thickness 0.010in --width 0.022in --json
q=$(echo "$out" | python3 -c "import json,sys; print(json.load(sys.stdin)['flow_mm3_per_s'])")
expect 0 "walk: the inverse" -- w flow --profile $profile --thickness 0.010in --flow "${q}mm3/s" --json
json_check "width round-trips" "abs(d['road_width_mm'] - 0.022 * 25.4) < 1e-9"
expect 66 "walk: an uncalibrated thickness" -- w flow --profile $profile --thickness 0.008in --width 0.02in
expect 64 "walk: width and flow at once" -- w flow --profile $profile --thickness 0.010in --width 0.02in --flow 1mm3/s
expect 0 "walk: plot" -- w plot --fit "$wfit" --out "$tmp/curves.svg" --units mm
python3 - "$tmp/curves.svg" "$flagged" <<'PY' && passes=$((passes + 1)) || { echo "FAIL: the plot"; failures=$((failures + 1)); }
import sys, xml.etree.ElementTree as ET
ns = {'s': 'http://www.w3.org/2000/svg'}
root = ET.parse(sys.argv[1]).getroot()
curves = root.findall('.//s:polyline[@class="curve"]', ns)
points = root.findall('.//s:circle[@class="point"]', ns)
outliers = root.findall('.//s:circle[@class="outlier"]', ns)
labels = {t.get('class'): t.text for t in root.findall('.//s:text', ns) if t.get('class') in ('x-label', 'y-label')}
assert len(curves) == 4 and all(len(c.get('points').split()) > 10 for c in curves), curves
assert len(points) == 11 and [o.get('data-measurement') for o in outliers] == [sys.argv[2]], (points, outliers)
assert labels == {'x-label': 'flow (mm3/s)', 'y-label': 'road width (mm)'}, labels
PY
if command -v rsvg-convert >/dev/null; then
  expect 0 "walk: plot as png" -- w plot --fit "$wfit" --out "$tmp/curves.png"
  if [[ "$(head -c 8 "$tmp/curves.png" | od -An -tx1 | tr -d ' \n')" == 89504e470d0a1a0a ]] &&
     [[ ! -e "$tmp/curves.png.tmp.svg" && ! -e "$tmp/curves.png.tmp.png" ]]; then
    passes=$((passes + 1))
  else
    echo "FAIL: curves.png is not a PNG, or temporary files were left"; failures=$((failures + 1))
  fi
else
  expect 1 "walk: png without a converter says so" -- w plot --fit "$wfit" --out "$tmp/curves.png"
  contains "a PNG needs rsvg-convert, which is not installed"
fi
expect 0 "walk: fit --plot writes the plot too" -- w fit --profile $profile --exclude-flagged --plot "$tmp/fit.svg"
[[ -s "$tmp/fit.svg" ]] && passes=$((passes + 1)) || { echo "FAIL: fit --plot wrote nothing"; failures=$((failures + 1)); }
expect 0 "walk: export" -- w export --profile $profile --out "$tmp/walk.json"
expect 0 "walk: import" -- "$fdmctl" calib import "$tmp/walk.json" --db "$tmp/walk-copy.sqlite"
contains "12 measurements"

echo "calib cli: $passes passed, $failures failed"
[[ $failures -eq 0 ]]
