#!/usr/bin/env bash
# fdmctl drive and fdmctl calib build against a real fdmd serving a real fdm-sim machine over a
# pty: every operation from the command line and from the console (a here-doc), each one
# executed by the machine by the time fdmctl says it is done (the simulator's own count of
# executed commands says so), a range of a program's z steps, Ctrl-C while waiting, a
# calibration block built and followed to its end, and the emergency stop during a job.
# Usage: fdmctl_drive_test.sh FDMCTL FDMD FDM_SIM
set -u
source "$(dirname "$0")/cli_test_lib.sh"
daemon_test_programs "$@"
cd "$tmp"

# api METHOD TARGET [JSON | @FILE]: fdmd's API over its Unix socket; prints the status, then
# the body.
api() {
  python3 - "$FDMD_SOCKET" "$@" <<'PY'
import http.client, socket, sys
class Unix(http.client.HTTPConnection):
    def __init__(self, path):
        super().__init__("fdmd", timeout=10)
        self.unix_path = path
    def connect(self):
        self.sock = socket.socket(socket.AF_UNIX)
        self.sock.connect(self.unix_path)
path, method, target = sys.argv[1:4]
body, headers = None, {}
if len(sys.argv) > 4:
    body = sys.argv[4]
    if body.startswith("@"):
        body = open(body[1:], "rb").read()
        headers["Content-Type"] = "application/octet-stream"
    else:
        headers["Content-Type"] = "application/json"
c = Unix(path)
c.request(method, target, body=body, headers=headers)
r = c.getresponse()
print(r.status)
print(r.read().decode().rstrip("\n"))
PY
}

executed() { sim_ctl '{"op": "status"}' status.commands_executed; }
report() { sim_ctl '{"op": "report"}' "report.$1"; }

# equals WANT GOT DESCRIPTION
equals() {
  if [[ "$2" != "$1" ]]; then
    echo "FAIL: $3: $2, wanted $1"; failures=$((failures + 1))
  else
    passes=$((passes + 1))
  fi
}

connected() { api GET /v1/machines/sim | tail -1 | grep -q '"link":"connected"'; }

start_sim

# Without fdmd, and wrong command lines (nothing is sent).
expect 1 "drive without fdmd" -- "$fdmctl" drive sim home
contains "fdmd is not running: no socket at $tmp/api.sock"
expect 64 "no operation" -- "$fdmctl" drive sim
contains "give a MACHINE and an OPERATION"
expect 64 "unknown operation" -- "$fdmctl" drive sim dance
contains "unknown operation 'dance'"
expect 64 "a length without its unit" -- "$fdmctl" drive sim jog --x 10
contains "--x: length '10' has no unit"
expect 64 "a jog without a move" -- "$fdmctl" drive sim jog --speed 20mm/s
contains "give --x, --y or --z"
expect 64 "a speed without /s" -- "$fdmctl" drive sim jog --x 1mm --speed 20mm
contains "--speed"
expect 64 "another operation's option" -- "$fdmctl" drive sim home --x 10mm
contains "--x is not an option of home"
expect 64 "a temperature without its heater" -- "$fdmctl" drive sim temp 270
contains "temp takes a heater (liquefier or chamber) and degrees"
expect 64 "a temperature that is not a number" -- "$fdmctl" drive sim temp liquefier hot
contains "'hot' is not a temperature in degrees Celsius"
expect 64 "bad steps" -- "$fdmctl" drive sim program x.fdmprog --steps 5-3
contains "--steps: '5-3' is not N or N-M"
expect 0 "help" -- "$fdmctl" drive --help
contains "console"

start_fdmd '"require_plate_clear": false' '"envelope_mm": [406.4, 355.6, 406.4],
  "link": {"heartbeat_ms": 100, "link_timeout_ms": 1000}'
wait_for 15 "fdmd connected to the simulator" -- connected

# Refusals of fdmd and of the daemon, with their exit codes.
expect 66 "an unknown machine" -- "$fdmctl" drive nope home
contains "no machine 'nope' is configured"
expect 64 "a machine name that is a path" -- "$fdmctl" drive ../sim home
contains "is not a name"
expect 64 "a jog before homing" -- "$fdmctl" drive sim jog --x 10mm
contains "home the machine first"
expect 64 "bad axes" -- "$fdmctl" drive sim home xq
contains "axes: 'xq'"

# Each operation is executed by the machine when fdmctl says it is done.
n0=$(executed)
expect 0 "home" -- "$fdmctl" drive sim home
contains "sim: homing: done in"
equals $((n0 + 1)) "$(executed)" "commands executed after home"
expect 0 "jog" -- "$fdmctl" drive sim jog --x 10mm --y 5mm --z 0.254mm --speed 30mm/s
contains "sim: jog to (10.000, 5.000, 0.254) mm: done in"
equals $((n0 + 3)) "$(executed)" "commands executed after the jog (a z step and a travel)"
expect 64 "a jog out of the envelope" -- "$fdmctl" drive sim jog --x 1000mm
contains "the move would leave the envelope: to (1010.000, 5.000, 0.254) mm"
expect 0 "heat and wait" -- "$fdmctl" drive sim temp liquefier 270C --wait
contains "sim: liquefier to 270.0 C, waiting: done in"
liquefier=$(sim_ctl '{"op": "status"}' status.liquefier_c)
python3 -c "assert abs($liquefier - 270) < 3, $liquefier" && passes=$((passes + 1)) ||
  { echo "FAIL: the liquefier is at $liquefier C after the wait"; failures=$((failures + 1)); }
roads=$(report roads_laid)
expect 0 "extrude" -- "$fdmctl" drive sim extrude --length 15mm --width 0.5mm --thickness 0.254mm
contains "sim: a 15 mm test road, 0.5 mm wide, 0.254 mm thick"
equals $((roads + 1)) "$(report roads_laid)" "roads laid after extrude"
expect 0 "no wait" -- "$fdmctl" drive sim home z --no-wait
contains "sim: homing: queued as machine commands"

# A program file, and a range of its z steps (after its homing and heating).
expect 0 "a part" -- "$fdmctl" generate block --size 10mm --out part.stl
expect 0 "its plan" -- "$fdmctl" plan part.stl --method local --out plan --quiet
steps=$(report z_steps)
expect 0 "z steps 2 to 3 of a program" -- "$fdmctl" drive sim program plan/local.fdmprog --steps 2-3
contains "plan/local.fdmprog: uploaded as program"
contains ": z steps 2 to 3 of"
contains "after its homing and heating: done in"
equals $((steps + 2)) "$(report z_steps)" "z steps built after the range"
expect 64 "z steps outside the program" -- "$fdmctl" drive sim program plan/local.fdmprog \
  --steps 2-9999
contains "z steps 2 to 9999 are not within 1 to"
head -c 200 plan/local.fdmprog >cut.fdmprog
expect 65 "a damaged program" -- "$fdmctl" drive sim program cut.fdmprog
contains "cut.fdmprog: the upload is not a valid program file"
expect 66 "a missing program" -- "$fdmctl" drive sim program missing.fdmprog
contains "missing.fdmprog"

# The console: the same operations as words; a bad line is reported and the rest go on.
n0=$(executed)
expect 64 "console" -- bash -c "\"$fdmctl\" drive sim console <<'EOF'
# homing first
home
jog x 10mm y -0mm speed 20mm/s
jog x 9999mm
temp chamber 70 wait
extrude 20mm
status
help
quit
home
EOF"
contains "sim: homing: done in"
contains "sim: jog to (10.000, 0.000, 0.000) mm: done in"
contains "fdmctl drive: line 4: jog: the move would leave the envelope"
contains "sim: chamber to 70.0 C, waiting: done in"
contains "sim: a 20 mm test road, 0.5 mm wide, 0.254 mm thick"
contains "sim: link connected, idle, executed up to machine index"
contains "temp liquefier|chamber DEGREES [wait]"
equals $((n0 + 4)) "$(executed)" "commands executed by the console (nothing after quit)"
long=$(head -c 2000 /dev/zero | tr '\0' 'x')
expect 64 "a console line too long" -- bash -c "printf 'home\n$long\nstop\n' | \"$fdmctl\" drive sim console"
contains "fdmctl drive: line 2: longer than 1024 bytes"
contains "emergency stop sent"

# Ctrl-C while waiting for a machine that has stopped draining its queue (the simulator's stall
# fault): the wait stops, the command stays queued, and the emergency stop discards it.
sim_ctl '{"op": "fault", "kind": "stall", "lasts_ms": 60000}' >/dev/null
n0=$(executed)
interrupt 130 "Ctrl-C while waiting" 5 -- "$fdmctl" drive sim home
contains "sim: homing: 0 of 1 commands executed after 2 s"
contains "stopped waiting: the commands are still queued on sim; 'fdmctl drive sim stop' stops them"
equals 1 "$(sim_ctl '{"op": "status"}' status.queued_commands)" "commands queued after Ctrl-C"
expect 0 "the emergency stop discards it" -- "$fdmctl" drive sim stop
contains "sim: emergency stop sent ahead of every queued command"
equals 0 "$(sim_ctl '{"op": "status"}' status.queued_commands)" "commands queued after the stop"
sim_ctl '{"op": "clear", "kind": "stall"}' >/dev/null
expect 0 "home after the stall" -- "$fdmctl" drive sim home
equals $((n0 + 1)) "$(executed)" "commands executed: the discarded home never ran"

# calib build: a fresh run's block built on the machine and followed to its end.
expect 0 "calib init" -- "$fdmctl" calib init --db calib.sqlite
expect_stdout 0 "new run" -- "$fdmctl" calib new-run --db calib.sqlite --profile "$profile" --json
run=$(echo "$out" | python3 -c "import json,sys; print(json.load(sys.stdin)['run']['id'])")
expect 64 "calib build without a machine" -- "$fdmctl" calib build "$run" --db calib.sqlite
contains "--machine is required"
expect 66 "calib build on an unknown machine" -- "$fdmctl" calib build "$run" --db calib.sqlite \
  --machine nope
expect 66 "calib build of a missing run" -- "$fdmctl" calib build 99 --db calib.sqlite --machine sim
roads=$(report roads_laid)
steps=$(report z_steps)
expect 1 "calib build recording in an fdmd without a database" -- "$fdmctl" calib build "$run" \
  --db calib.sqlite --machine sim
contains "fdmd has no calibration_db configured"
contains "(--no-record builds the block without recording)"
equals "$roads" "$(report roads_laid)" "roads laid by the refused build"
expect 0 "calib build" -- "$fdmctl" calib build "$run" --db calib.sqlite --machine sim --no-record
contains "the whole program, "
contains "commands: done in"
contains "the block of run $run is built on sim: 270 roads in 90 z steps"
contains "fdmctl calib measure $run --db calib.sqlite --file sheet.csv"
equals $((roads + 270)) "$(report roads_laid)" "roads the block laid"
equals $((steps + 90)) "$(report z_steps)" "z steps the block built"
expect 0 "the sheet it names" -- "$fdmctl" calib sheet "$run" --db calib.sqlite --out sheet.csv
expect 0 "calib measure is what it says" -- "$fdmctl" calib measure --help
contains "--file SHEET.csv"

# The emergency stop during a job: the job becomes interrupted and the machine stops.
sim_ctl '{"op": "speed", "speed_factor": 1}' >/dev/null
hash=$(api POST /v1/parts @part.stl | tail -1 |
  python3 -c "import json,sys; print(json.load(sys.stdin)['hash'])")
job=$(api POST /v1/jobs "{\"name\": \"block\", \"machine\": \"sim\",
                          \"parts\": [{\"name\": \"part.stl\", \"hash\": \"$hash\"}]}" |
  tail -1 | python3 -c "import json,sys; print(json.load(sys.stdin)['id'])")
printing() { api GET "/v1/jobs/$job" | tail -1 | grep -q '"state":"printing"'; }
wait_for 30 "job $job printing" -- printing
expect 1 "drive is refused during a job" -- "$fdmctl" drive sim home
contains "machine 'sim' is busy with job $job"
expect 0 "the emergency stop during the job" -- "$fdmctl" drive sim stop
contains "job $job is interrupted"
out=$(api GET "/v1/jobs/$job" | tail -1)
json_ok "d['state'] == 'interrupted' and d['events'][-1]['reason'] == 'emergency stop by the operator'"
n0=$(executed)
sleep 0.5
equals "$n0" "$(executed)" "commands executed after the emergency stop"

echo "fdmctl drive: $passes passed, $failures failed"
[[ $failures -eq 0 ]]
