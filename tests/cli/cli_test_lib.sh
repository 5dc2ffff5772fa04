# Shared helpers for the CLI test scripts: run a command, check its exit code and its output,
# count passes and failures, and run fdmd on a simulated machine. Source it after setting `set -u`.
failures=0
passes=0

# exit_is WANT GOT DESCRIPTION OUTPUT: counts a pass when the exit codes agree, else a failure
# with the start of OUTPUT.
exit_is() {
  if [[ $2 -ne $1 ]]; then
    echo "FAIL: $3: exit $2, wanted $1"; echo "$4" | head -20; failures=$((failures + 1))
  else
    passes=$((passes + 1))
  fi
}

# expect CODE DESCRIPTION -- COMMAND...: runs COMMAND, checks its exit code; output in $out.
expect() {
  local want=$1 what=$2
  shift 3
  out=$("$@" 2>&1)
  local got=$?
  exit_is "$want" "$got" "$what" "$out"
}

# expect_stdout CODE DESCRIPTION -- COMMAND...: as expect, but $out is the standard output only
# (for checking a JSON document) and $err the standard error.
expect_stdout() {
  local want=$1 what=$2
  shift 3
  out=$("$@" 2>"${TMPDIR:-/tmp}/cli_test_err.$$")
  local got=$?
  err=$(cat "${TMPDIR:-/tmp}/cli_test_err.$$"); rm -f "${TMPDIR:-/tmp}/cli_test_err.$$"
  exit_is "$want" "$got" "$what" "$err"
}

# json_ok EXPR: the last output parses as JSON (strict UTF-8), and the Python expression EXPR
# holds for it as d.
json_ok() {
  if echo "$out" | PYTHONIOENCODING=utf-8 python3 -c "import json,sys; d=json.load(sys.stdin); assert $1, d"; then
    passes=$((passes + 1))
  else
    echo "FAIL: not valid JSON, or not $1:"; echo "$out" | head -5; failures=$((failures + 1))
  fi
}

# contains TEXT: the last command's output holds TEXT.
contains() {
  if [[ "$out" != *"$1"* ]]; then
    echo "FAIL: output lacks '$1':"; echo "$out" | head -30; failures=$((failures + 1))
  else
    passes=$((passes + 1))
  fi
}

# interrupt CODE DESCRIPTION SECONDS -- COMMAND...: runs COMMAND in the background, sends it
# SIGINT (Ctrl-C) after SECONDS, waits for it and checks its exit code; output in $out.
interrupt() {
  local want=$1 what=$2 after=$3
  shift 4
  local log="${TMPDIR:-/tmp}/cli_test_int.$$"
  "$@" >"$log" 2>&1 &
  local pid=$!
  sleep "$after"
  # A command started with & by a shell without job control begins with SIGINT ignored, until
  # it installs its own handler; on a slow machine (sanitizers) that may be later than `after`.
  # So SIGINT is sent every half second until the command ends (at most a minute).
  local tries=0 state
  while [ "$tries" -lt 120 ]; do
    state=$(sed -E 's/.*\) (.).*/\1/' "/proc/$pid/stat" 2>/dev/null) || break
    [ -z "$state" ] || [ "$state" = Z ] && break  # gone, or ended and not yet waited for
    kill -INT "$pid" 2>/dev/null || break
    sleep 0.5
    tries=$((tries + 1))
  done
  wait "$pid"
  local got=$?
  out=$(cat "$log"); rm -f "$log"
  exit_is "$want" "$got" "$what" "$out"
}

# fail DESCRIPTION: counts a failure.
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# wait_for SECONDS DESCRIPTION -- COMMAND...: runs COMMAND every 0.1 s until it succeeds; a pass
# when it does within SECONDS, else a failure (and status 1).
wait_for() {
  local limit=$1 what=$2
  shift 3
  local end=$((SECONDS + limit))
  until "$@" >/dev/null 2>&1; do
    if ((SECONDS >= end)); then fail "$what: not within $limit s"; return 1; fi
    sleep 0.1
  done
  passes=$((passes + 1))
}

# fdmd on fdm-sim: the script sets $fdmctl, $fdmd and $sim to the programs, calls
# daemon_test_folder, then start_sim and start_fdmd. Everything lives in the temporary folder
# $tmp: the simulator's pty $tmp/sim and control socket $tmp/sim.ctl, fdmd's configuration
# $tmp/fdmd.conf, its state $tmp/state and its socket $tmp/api.sock (exported as FDMD_SOCKET),
# and the logs sim.log and fdmd.log. The machine's profile is $profile. When the script exits,
# $follower (a background fdmctl the script may set), fdmd and the simulator are ended with
# SIGTERM and the folder is removed.
daemon_test_folder() {
  tmp=$(mktemp -d)
  sim_pid=
  fdmd_pid=
  follower=
  profile=p400-t12-270-70-raster
  trap daemon_test_cleanup EXIT
  export FDMD_SOCKET=$tmp/api.sock
}

# daemon_test_programs FDMCTL FDMD FDM-SIM: the programs a daemon test runs, then
# daemon_test_folder.
daemon_test_programs() {
  fdmctl=$1
  fdmd=$2
  sim=$3
  daemon_test_folder
}

# sim_ctl JSON [KEY]: a request to the simulator's control socket; prints the answer, or its KEY.
sim_ctl() {
  python3 - "$tmp/sim.ctl" "$@" <<'PY'
import json, socket, sys
s = socket.socket(socket.AF_UNIX)
s.connect(sys.argv[1])
s.sendall(sys.argv[2].encode() + b"\n")
buf = b""
while not buf.endswith(b"\n"):
    chunk = s.recv(1 << 20)
    if not chunk:
        break
    buf += chunk
d = json.loads(buf)
assert d["ok"], d
if len(sys.argv) > 3:
    for key in sys.argv[3].split("."):
        d = d[key]
print(d)
PY
}

# job_is JOB PYTHON-EXPR: the job's JSON (fdmctl status JOB --json) satisfies EXPR as d.
job_is() {
  "$fdmctl" status "$1" --json 2>/dev/null |
    python3 -c "import json,sys; d=json.load(sys.stdin); sys.exit(0 if ($2) else 1)"
}

daemon_test_cleanup() {
  local pid
  for pid in $follower $fdmd_pid $sim_pid; do kill -TERM "$pid" 2>/dev/null; done
  for pid in $follower $fdmd_pid $sim_pid; do wait "$pid" 2>/dev/null; done
  rm -rf "$tmp"
}

# start_sim [FDM-SIM SERVE OPTIONS...]: fdm-sim serves one machine at full speed on $tmp/sim;
# waits until its pty and its control socket are there.
start_sim() {
  "$sim" serve --link "$tmp/sim" --control "$tmp/sim.ctl" --speed max "$@" >>"$tmp/sim.log" 2>&1 &
  sim_pid=$!
  wait_for 10 "fdm-sim serves its pty" -- test -e "$tmp/sim" -a -S "$tmp/sim.ctl"
}

# start_fdmd QUEUE_MEMBERS MACHINE_MEMBERS [TOP_MEMBERS]: writes $tmp/fdmd.conf (the JSON members
# QUEUE_MEMBERS in "queue", such as '"require_plate_clear": false'; one machine "sim" on the
# simulator's pty with the profile $profile and the further members MACHINE_MEMBERS, such as its
# envelope_mm and link; TOP_MEMBERS, each followed by a comma, at the top, such as
# '"calibration_db": "calib.sqlite",'), starts fdmd on it and waits until it answers on its socket.
start_fdmd() {
  cat >"$tmp/fdmd.conf" <<EOF
{${3:-} "state_directory": "state", "api": {"socket": "api.sock"},
 "queue": {$1},
 "machines": [{"name": "sim", "device": "$tmp/sim", "profile": "$profile",
               $2}]}
EOF
  "$fdmd" --config "$tmp/fdmd.conf" >>"$tmp/fdmd.log" 2>&1 &
  fdmd_pid=$!
  wait_for 20 "fdmd answers" -- "$fdmctl" status
}

# stop_fdmd: ends fdmd with SIGTERM; a failure unless it exits 0.
stop_fdmd() {
  kill -TERM "$fdmd_pid"
  wait "$fdmd_pid"
  local rc=$?
  [[ $rc -eq 0 ]] || fail "fdmd exited $rc on SIGTERM"
  fdmd_pid=
}
