# Shared helpers for the CLI test scripts: run a command, check its exit code and its output,
# count passes and failures. Source it after setting `set -u`.
failures=0
passes=0

# expect CODE DESCRIPTION -- COMMAND...: runs COMMAND, checks its exit code; output in $out.
expect() {
  local want=$1 what=$2
  shift 3
  out=$("$@" 2>&1)
  local got=$?
  if [[ $got -ne $want ]]; then
    echo "FAIL: $what: exit $got, wanted $want"; echo "$out" | head -20; failures=$((failures + 1))
  else
    passes=$((passes + 1))
  fi
}

# expect_stdout CODE DESCRIPTION -- COMMAND...: as expect, but $out is the standard output only
# (for checking a JSON document) and $err the standard error.
expect_stdout() {
  local want=$1 what=$2
  shift 3
  out=$("$@" 2>"${TMPDIR:-/tmp}/cli_test_err.$$")
  local got=$?
  err=$(cat "${TMPDIR:-/tmp}/cli_test_err.$$"); rm -f "${TMPDIR:-/tmp}/cli_test_err.$$"
  if [[ $got -ne $want ]]; then
    echo "FAIL: $what: exit $got, wanted $want"; echo "$err" | head -20; failures=$((failures + 1))
  else
    passes=$((passes + 1))
  fi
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
