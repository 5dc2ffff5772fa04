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

# contains TEXT: the last command's output holds TEXT.
contains() {
  if [[ "$out" != *"$1"* ]]; then
    echo "FAIL: output lacks '$1':"; echo "$out" | head -30; failures=$((failures + 1))
  else
    passes=$((passes + 1))
  fi
}
