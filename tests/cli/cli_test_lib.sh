# Shared helpers for the CLI test scripts: run a command, check its exit code and its output,
# count passes and failures. Source it after setting `set -u`.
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
