#!/usr/bin/env bash
# What a machine reports of itself, through fdmd, from the command line: fdm-sim serves a machine
# with a plate sensor and a road gauge (link protocol 1.2). `fdmctl calib build` has fdmd record
# the gauge's measurements of the block in the run, and they fit; the block left on the plate
# holds the next job, even past the operator's `plate-clear`, until the simulated operator takes
# it off and the sensor says so; a finished job holds the one after it the same way.
# Usage: fdmctl_machine_reports_test.sh FDMCTL FDMD FDM-SIM
set -u
source "$(dirname "$0")/cli_test_lib.sh"
daemon_test_programs "$@"
cd "$tmp"

# machine_is PYTHON-EXPR: the first machine of fdmctl status --json satisfies EXPR as m.
machine_is() {
  "$fdmctl" status --json 2>/dev/null |
    python3 -c "import json,sys; m=json.load(sys.stdin)['machines'][0]; sys.exit(0 if ($1) else 1)"
}

# The calibration database fdmd records in, with a fresh run of the machine's profile.
expect 0 "calib init" -- "$fdmctl" calib init --db calib.sqlite
expect_stdout 0 "new run" -- "$fdmctl" calib new-run --db calib.sqlite --profile "$profile" --json
run=$(echo "$out" | python3 -c "import json,sys; print(json.load(sys.stdin)['run']['id'])")

start_sim --plate-sensor --road-gauge --set liquefier_time_constant_s=1 \
  --set chamber_time_constant_s=1
start_fdmd '"require_plate_clear": true' '"envelope_mm": [254, 254, 254]' \
  '"calibration_db": "calib.sqlite",'
"$fdmctl" generate sphere --size 12mm --facets 300 --out part.stl >/dev/null ||
  fail "generate the part"

# The sensor reports an empty plate at once.
wait_for 10 "the plate sensor reports the plate clear" -- machine_is 'm["plate_sensor"] == "clear"'

# 1. The block, built and measured by the machine, recorded in the run, and fitted.
expect 0 "calib build" -- "$fdmctl" calib build "$run" --db calib.sqlite --machine sim
contains "the block of run $run is built on sim: 270 roads in 90 z steps"
contains "fdmd recorded 270 measurements from sim's road gauge in run $run"
contains "fdmctl calib fit --db calib.sqlite --profile $profile"
expect_stdout 0 "the run's measurements" -- "$fdmctl" calib show --run "$run" --db calib.sqlite \
  --json
count=$(echo "$out" | python3 -c "import json,sys; print(len(json.load(sys.stdin)['measurements']))")
[[ $count == 270 ]] || fail "the run holds $count measurements, not 270"
passes=$((passes + 1))
contains "machine sim (its road gauge)"
expect 0 "fit the machine's measurements" -- "$fdmctl" calib fit --db calib.sqlite \
  --profile "$profile"
expect 0 "calib build --no-record measures nothing" -- "$fdmctl" calib build "$run" \
  --db calib.sqlite --machine sim --no-record
contains "Next: measure the width of every road of the block"
expect_stdout 0 "the run's measurements after --no-record" -- "$fdmctl" calib show --run "$run" \
  --db calib.sqlite --json
count=$(echo "$out" | python3 -c "import json,sys; print(len(json.load(sys.stdin)['measurements']))")
[[ $count == 270 ]] || fail "--no-record recorded: the run holds $count measurements"

# 2. The block is still on the plate: a job waits, whatever the operator says.
wait_for 10 "the plate sensor reports the block" -- machine_is 'm["plate_sensor"] == "occupied"'
expect 0 "submit with the block on the plate" -- "$fdmctl" submit part.stl --machine sim
j1=1
wait_for 30 "the job is sliced" -- job_is $j1 'd["state"] == "ready"'
expect 0 "the operator's plate-clear" -- "$fdmctl" plate-clear sim
wait_for 10 "the job is held for the part on the plate" -- \
  machine_is 'm["activity"] == "waiting: the sensor sees a part on the plate"'
sleep 1.5
job_is $j1 'd["state"] == "ready"' || fail "job $j1 started with the block on the plate"
expect 0 "status names the sensor" -- "$fdmctl" status
contains "waiting: the sensor sees a part on the plate"
contains "clear (sensor: occupied)"
# The simulated operator takes the block off; the sensor says so and the job runs.
sim_ctl '{"op": "plate-clear"}' >/dev/null || fail "the simulator's plate-clear"
wait_for 60 "job $j1 done once the plate is clear" -- job_is $j1 'd["state"] == "done"'

# 3. The next job waits for the part to come off; the sensor alone confirms it.
expect 0 "submit the next job" -- "$fdmctl" submit part.stl --machine sim
j2=2
wait_for 30 "the next job is sliced" -- job_is $j2 'd["state"] == "ready"'
sleep 1.5
job_is $j2 'd["state"] == "ready"' || fail "job $j2 started with job $j1's part on the plate"
sim_ctl '{"op": "plate-clear"}' >/dev/null || fail "the simulator's plate-clear"
wait_for 60 "job $j2 done once the sensor reports the plate clear" -- \
  job_is $j2 'd["state"] == "done"'
expect 0 "show the second job" -- "$fdmctl" show $j2
contains "done"
expect_stdout 0 "the machine's plate events" -- "$fdmctl" status --json
echo "$out" | grep -q '"plate_sensor": *"occupied"' || fail "the part of job $j2 is not reported"

stop_fdmd
echo "fdmctl_machine_reports: $passes passed, $failures failed in $SECONDS s"
[[ $failures -eq 0 ]]
