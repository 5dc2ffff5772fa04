#!/usr/bin/env bash
# fdmctl against a real fdmd serving a real fdm-sim on a pty, in a temporary folder: submit and
# follow to done, list, show, pause and resume, Ctrl-C, fdmd restarted under a follower, the
# plate, a start time, cancel, delete, and the errors and exit codes.
# Usage: fdmctl_daemon_test.sh FDMCTL FDMD FDM-SIM
set -u
source "$(dirname "$0")/cli_test_lib.sh"
daemon_test_programs "$@"
started=$SECONDS


# sim_speed N|max: the simulated seconds per wall second, through fdm-sim's control socket.
sim_speed() {
  python3 - "$tmp/sim.ctl" "$1" <<'EOF'
import json, socket, sys
s = socket.socket(socket.AF_UNIX)
s.connect(sys.argv[1])
v = sys.argv[2]
s.sendall((json.dumps({"op": "speed", "speed_factor": v if v == "max" else float(v)}) + "\n").encode())
assert json.loads(s.makefile().readline())["ok"]
EOF
}

envelope='"envelope_mm": [200, 200, 150]'

# Heaters that settle in seconds, so the machine heats at once at any speed.
start_sim --set liquefier_time_constant_s=1 --set chamber_time_constant_s=1

# Before fdmd runs: nothing listens, and fdmctl says so with 69.
expect 69 "no fdmd" -- "$fdmctl" status
contains "fdmd is not running: no socket at $tmp/api.sock"
contains "FDMD_SOCKET"
expect 69 "no fdmd for a job" -- "$fdmctl" show 1
python3 -c "import socket,sys; s=socket.socket(socket.AF_UNIX); s.bind(sys.argv[1])" "$tmp/stale.sock"
expect 69 "a socket nobody listens on" -- "$fdmctl" jobs --socket "$tmp/stale.sock"
contains "nothing listens on $tmp/stale.sock"

start_fdmd '"require_plate_clear": false' "$envelope"
"$fdmctl" generate sphere --size 20mm --facets 500 --out "$tmp/part.stl" >/dev/null ||
  fail "generate the part"

# 1. Submit and follow to done (not a terminal: plain lines).
expect 0 "submit --follow to done" -- "$fdmctl" submit "$tmp/part.stl" --machine sim --follow
contains "uploaded $tmp/part.stl: 528 facets"
contains "job 1 (part) submitted to sim: "
contains "job 1 printing on sim: "
contains "of 7315 commands)"
contains "elapsed"
contains "to go, done by"
contains "printing -> done"
contains "job 1 done: built: 7315 commands"
[[ "$out" != *$'\033'* ]] || fail "plain output has terminal escapes"
j1=1

# 2. jobs lists it; show lists its events in order.
expect 0 "jobs" -- "$fdmctl" jobs
contains "part"
contains " done "
expect 0 "jobs --state" -- "$fdmctl" jobs --state printing,paused
contains "no jobs match"
expect_stdout 0 "jobs --json" -- "$fdmctl" jobs --json --all
json_ok 'd["jobs"][0]["id"] == 1 and d["jobs"][0]["state"] == "done" and d["next_before"] is None'
expect 0 "show" -- "$fdmctl" show $j1
contains "-> queued                submitted ("
contains "queued -> slicing"
contains "slicing -> ready         sliced (local): 121 z steps"
contains "ready -> printing"
contains "printing -> done"
contains "z steps recorded"
order=$(echo "$out" | grep -o -- '-> [a-z]*' | tr '\n' ' ')
[[ "$order" == "-> queued -> slicing -> ready -> printing -> done " ]] ||
  fail "events out of order: $order"
expect_stdout 0 "show --json" -- "$fdmctl" show $j1 --json
json_ok '[e["to"] for e in d["events"]] == ["queued", "slicing", "ready", "printing", "done"]'
expect_stdout 0 "status --json" -- "$fdmctl" status --json
json_ok 'd["status"]["jobs"]["done"] == 1 and d["machines"][0]["name"] == "sim"'
expect 0 "status" -- "$fdmctl" status
contains "jobs: 1 done (1 in all)"
contains "connected"
expect_stdout 0 "follow a done job as JSON lines" -- "$fdmctl" status $j1 --follow --json
json_ok 'd["event"] == "end" and d["data"]["state"] == "done"'

# A part over 64 MiB but within fdmd's queue.max_parts_mib (256 by default) is uploaded and
# checked by fdmd (these zeros are no STL).
truncate -s 65M "$tmp/zeros.stl"
expect 65 "a part of 65 MiB is fdmd's to check" -- "$fdmctl" submit "$tmp/zeros.stl" --machine sim
contains "(400 bad_stl)"

# 3. A longer job: pause, resume, Ctrl-C of a follower, fdmd restarted under a follower.
# The simulator runs at 50 times real time while the job is watched, and as fast as it can
# where the test waits for the machine (a pause lands at the end of the z steps it holds).
sim_speed 50
expect 0 "submit the longer job" -- "$fdmctl" submit "$tmp/part.stl" --machine sim --name longer \
  --priority 5 --corner 10mm,20mm,0mm
j2=2
contains "job $j2 (longer) submitted to sim"
wait_for 30 "the longer job is past heating" -- \
  job_is $j2 'd["state"] == "printing" and d["progress"]["commands_executed"] > 20'
interrupt 130 "Ctrl-C stops following" 1.5 -- "$fdmctl" status $j2 --follow
contains "stopped following; job $j2 goes on"
job_is $j2 'd["state"] == "printing"' || fail "Ctrl-C of a follower changed the job"
expect 0 "jobs shows the progress" -- "$fdmctl" jobs --machine sim --limit 1
contains "printing"
contains "% z "
contains "(older jobs are not listed: --all lists every one)"

"$fdmctl" status $j2 --follow >"$tmp/follow.log" 2>&1 &
follower=$!
sim_speed max
expect 0 "pause" -- "$fdmctl" pause $j2
contains "job $j2 (longer): paused (paused before z step"
contains "fdmctl resume $j2 goes on"
sim_speed 50
expect 0 "status of the paused job" -- "$fdmctl" status $j2
contains "paused"
expect 1 "pause a done job" -- "$fdmctl" pause $j1
contains "job $j1 is done: only a printing job can be paused (409 conflict)"
expect 0 "resume" -- "$fdmctl" resume $j2
contains "job $j2 (longer): printing on sim"
sleep 0.5
sim_speed max
stop_fdmd  # pauses the build at its next safe point
# From now on with a clear plate required, and parts of at most 1 MiB.
start_fdmd '"require_plate_clear": true, "max_parts_mib": 1' "$envelope"
expect 0 "resume after the restart" -- "$fdmctl" resume $j2
sim_speed max
wait "$follower"
rc=$?
follower=
out=$(cat "$tmp/follow.log")
exit_is 0 $rc "the follower of a restarted fdmd" "$out"
contains "lost fdmd ("
contains "reconnecting"
contains "reconnected to fdmd: job $j2 is "
contains "printing -> paused"
contains "paused -> printing"
contains "job $j2 done: built"
expect 0 "show the placed part" -- "$fdmctl" show $j2
contains "corner at (10, 20, 0) mm"
contains "priority 5"

# 4. A clear plate is now required: the next job waits for it.
expect 0 "submit a job that needs the plate" -- "$fdmctl" submit "$tmp/part.stl" --machine sim \
  --name plate
j3=3
contains "plate not confirmed clear"
wait_for 20 "the job is sliced" -- job_is $j3 'd["state"] == "ready"'
wait_for 10 "the job waits for the plate" -- \
  bash -c "'$fdmctl' status $j3 | grep -q 'waiting for the plate of sim to be confirmed clear'"
expect 0 "status names what to do" -- "$fdmctl" status $j3
contains "ready, waiting for the plate of sim to be confirmed clear: fdmctl plate-clear sim"
expect 0 "status shows the machine waiting" -- "$fdmctl" status
contains "waiting for the plate"
expect 0 "plate-clear" -- "$fdmctl" plate-clear sim
contains "plate confirmed clear"
if command -v script >/dev/null; then
  # On a terminal the line is redrawn in place.
  expect 0 "follow on a terminal" -- env TERM=xterm script -qec "'$fdmctl' status $j3 --follow" /dev/null
  contains $'\r\033[K'
  contains "ETA"
  contains "job $j3 done"
else
  expect 0 "follow the plate job" -- "$fdmctl" status $j3 --follow
fi
contains "ready -> printing"

# 5. A start time, cancel and delete.
later=$(date -d '+2 hours' +%Y-%m-%dT%H:%M)
expect_stdout 0 "submit with a start time" -- "$fdmctl" submit "$tmp/part.stl" --machine sim \
  --not-before "$later" --name later --json
json_ok 'd["job"]["id"] == 4 and d["job"]["not_before"] is not None and d["uploads"][0]["facets"] == 528'
j4=4
wait_for 20 "the job with a start time is sliced" -- job_is $j4 'd["state"] == "ready"'
expect 0 "status of a job with a start time" -- "$fdmctl" status $j4
contains "ready, waiting for its start time"
expect 0 "cancel a waiting job" -- "$fdmctl" cancel $j4
contains "job $j4 (later): cancelled"
expect 1 "cancel it again" -- "$fdmctl" cancel $j4
contains "(409 conflict)"
expect 0 "plate-clear for the next" -- "$fdmctl" plate-clear sim
sim_speed 50
expect 0 "submit a job to cancel while it prints" -- "$fdmctl" submit "$tmp/part.stl" \
  --machine sim --name aborted
j5=5
wait_for 20 "it prints" -- job_is $j5 'd["state"] == "printing" and d["progress"] is not None'
expect 0 "cancel a printing job" -- "$fdmctl" cancel $j5
contains "job $j5 (aborted): cancelled"
sim_speed max
expect 1 "follow a cancelled job" -- "$fdmctl" status $j5 --follow
contains "job $j5 cancelled"
expect 0 "jobs --state cancelled" -- "$fdmctl" jobs --state cancelled
contains "later"
contains "aborted"
expect 0 "delete" -- "$fdmctl" delete $j4
contains "job $j4 deleted"
expect 66 "show a deleted job" -- "$fdmctl" show $j4
contains "no job $j4 (404 not_found)"

# JSON lines while a job is followed: the submission, its events as fdmd sent them, its end.
expect 0 "plate-clear for the JSON job" -- "$fdmctl" plate-clear sim
expect_stdout 0 "submit --follow --json" -- "$fdmctl" submit "$tmp/part.stl" --machine sim \
  --name lines --follow --json
if echo "$out" | python3 -c '
import json, sys
docs = [json.loads(line) for line in sys.stdin if line.strip()]
assert docs[0]["job"]["state"] in ("queued", "slicing") and docs[0]["uploads"][0]["facets"] == 528, docs[0]
events = [d["event"] for d in docs[1:]]
assert "progress" in events and "job" in events, events
progress = [d["data"] for d in docs[1:] if d["event"] == "progress"]
assert all(p["commands_total"] == 7315 and p["z_steps"] == 121 for p in progress)
assert docs[-1]["event"] == "end" and docs[-1]["data"]["state"] == "done", docs[-1]
'; then
  passes=$((passes + 1))
else
  fail "the JSON lines of a followed job"; echo "$out" | head -5
fi

# status --follow without a job follows the jobs submitted while it follows, to their end. The
# first job builds at 50 times real time, so it is still unfinished when the second is submitted.
expect 0 "plate-clear for the followed jobs" -- "$fdmctl" plate-clear sim
sim_speed 50
expect 0 "submit the first followed job" -- "$fdmctl" submit "$tmp/part.stl" --machine sim \
  --name first
j7=7
contains "job $j7 (first) submitted"
"$fdmctl" status --follow >"$tmp/follow.log" 2>&1 &
follower=$!
wait_for 10 "status --follow follows job $j7" -- grep -q "job $j7 " "$tmp/follow.log"
expect 0 "submit a job while status --follow runs" -- "$fdmctl" submit "$tmp/part.stl" \
  --machine sim --name second
j8=8
contains "job $j8 (second) submitted"
wait_for 10 "status --follow follows job $j8 too" -- grep -q "job $j8 " "$tmp/follow.log"
sim_speed max
wait_for 30 "the first followed job is done" -- job_is $j7 'd["state"] == "done"'
expect 0 "plate-clear for the second" -- "$fdmctl" plate-clear sim
wait_for 30 "status --follow ends with the second job" -- bash -c "! kill -0 $follower"
wait "$follower"
rc=$?
follower=
out=$(cat "$tmp/follow.log")
exit_is 0 $rc "status --follow of two jobs" "$out"
contains "job $j7 done: built"
contains "job $j8  -> queued"
contains "job $j8 done: built"

# 6. Errors and their exit codes.
expect 1 "resume a done job" -- "$fdmctl" resume $j1
contains "job $j1 is done: only a paused or interrupted job can be resumed (409 conflict)"
expect 66 "an unknown job" -- "$fdmctl" show 12345
contains "no job 12345 (404 not_found)"
expect 66 "pause an unknown job" -- "$fdmctl" pause 12345
expect 66 "status of an unknown job" -- "$fdmctl" status 12345 --follow
expect 64 "not a job id" -- "$fdmctl" show j-1
contains "'j-1' is not a job id"
expect 66 "plate-clear of an unknown machine" -- "$fdmctl" plate-clear nope
contains "no machine 'nope' is configured"
echo "solid nothing" >"$tmp/bad.stl"
echo "this is not a mesh" >>"$tmp/bad.stl"
expect 65 "a bad STL" -- "$fdmctl" submit "$tmp/bad.stl" --machine sim
contains "(400 bad_stl)"
contains "bad.stl"
: >"$tmp/empty.stl"
expect 65 "an empty STL" -- "$fdmctl" submit "$tmp/empty.stl" --machine sim
contains "the STL is empty (0 bytes) (400 bad_stl)"
truncate -s 2M "$tmp/zeros.stl"
expect 65 "a part over fdmd's queue.max_parts_mib" -- "$fdmctl" submit "$tmp/zeros.stl" \
  --machine sim
contains "the part has 2 MiB, over the limit of 1 MiB (queue.max_parts_mib) (413 payload_too_large)"
truncate -s 5G "$tmp/zeros.stl"
expect 65 "a part larger than any fdmd takes" -- "$fdmctl" submit "$tmp/zeros.stl" --machine sim
contains "$tmp/zeros.stl: 5 GiB, over the largest part fdmd takes (4 GiB: queue.max_parts_mib is at most 4096 MiB)"
expect 66 "a missing part" -- "$fdmctl" submit "$tmp/none.stl" --machine sim
contains "$tmp/none.stl"
expect 64 "an unknown machine" -- "$fdmctl" submit "$tmp/part.stl" --machine nope
contains "--machine: no machine 'nope' is configured"
expect 64 "no machine" -- "$fdmctl" submit "$tmp/part.stl"
contains "option --machine NAME is required"
expect 64 "a bad start time" -- "$fdmctl" submit "$tmp/part.stl" --machine sim --not-before 25:00
contains "the hour 25 is not 0 to 23"
expect 64 "a priority out of range" -- "$fdmctl" submit "$tmp/part.stl" --machine sim --priority 5000
expect 64 "a corner without units" -- "$fdmctl" submit "$tmp/part.stl" --machine sim --corner 1,2,3
contains "--corner '1,2,3'"
expect 64 "corners for fewer parts" -- "$fdmctl" submit "$tmp/part.stl" "$tmp/part.stl" \
  --machine sim --corner 0mm,0mm,0mm
expect 64 "a bad state" -- "$fdmctl" jobs --state bogus
contains "'bogus' is not a job state"
expect_stdout 0 "refused submissions made no job" -- "$fdmctl" status --json
json_ok 'd["status"]["jobs_total"] == 7'
expect 0 "help of a daemon command" -- "$fdmctl" status --help
contains "--socket PATH"
contains "69 fdmd is not running"
expect 0 "fdmctl help" -- "$fdmctl" --help
contains "plate-clear MACHINE"

# The socket refuses a user outside its group: 77, with the owner, group and mode.
if [[ $(id -u) -eq 0 ]] && command -v setpriv >/dev/null &&
  setpriv --reuid=65534 --regid=65534 --clear-groups "$fdmctl" --version >/dev/null 2>&1; then
  chmod 755 "$tmp"
  expect 77 "permission on the socket" -- \
    setpriv --reuid=65534 --regid=65534 --clear-groups "$fdmctl" status
  contains "permission denied on the socket $tmp/api.sock"
  chmod 700 "$tmp"
fi

stop_fdmd
echo "fdmctl_daemon: $passes passed, $failures failed in $((SECONDS - started)) s"
[[ $failures -eq 0 ]]
