# Shared set-up of the fdmd bench scripts: source it with the script's name and the tools it
# needs beyond build/bin/{fdmd,fdm-sim,fdmctl}. Everything lives in the temporary folder $work,
# removed with every process started here when the script exits.
#   bench_setup NAME TOOL...          checks the tools, makes $work, arms the clean-up
#   bench_start_sim SERVE-OPTIONS...  fdm-sim serves $work/sim (control socket $work/sim.ctl)
#   bench_start_fdmd QUEUE-MEMBERS    fdmd on it, one machine "sim"; $fdmd is its pid
#   api CURL-ARGS...                  fdmd's API over its socket
#   kb FIELD                          a field of fdmd's /proc status (VmRSS, VmHWM), in kB
#   mb KB                             kB as MB with one decimal
set -euo pipefail
cd "$(dirname "$0")/.."

bench_setup() {
  local name=$1 tool
  shift
  for tool in build/bin/fdmd build/bin/fdm-sim build/bin/fdmctl "$@"; do
    command -v "$tool" >/dev/null || { echo "$name: $tool not found" >&2; exit 1; }
  done
  work=$(mktemp -d)
  pids=()
  trap bench_cleanup EXIT
}

bench_cleanup() {
  local p
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}

bench_start_sim() {
  build/bin/fdm-sim serve --link "$work/sim" --control "$work/sim.ctl" "$@" >"$work/sim.log" 2>&1 &
  pids+=($!)
  for _ in $(seq 100); do [ -e "$work/sim" ] && [ -S "$work/sim.ctl" ] && break; sleep 0.05; done
}

bench_start_fdmd() {
  cat >"$work/fdmd.conf" <<CONF
{"state_directory": "$work/state", "api": {"socket": "$work/api.sock"},
 "queue": {$1},
 "machines": [{"name": "sim", "device": "$work/sim", "profile": "p400-t12-270-70-raster",
               "envelope_mm": [254, 254, 254]}]}
CONF
  build/bin/fdmd --config "$work/fdmd.conf" >"$work/fdmd.log" 2>&1 &
  fdmd=$!
  pids+=($fdmd)
  for _ in $(seq 100); do api http://fdmd/v1/status >/dev/null 2>&1 && break; sleep 0.05; done
}

api() { curl -sf --unix-socket "$work/api.sock" "$@"; }
kb() { sed -n "s/^$1:[[:space:]]*\([0-9]*\) kB/\1/p" "/proc/$fdmd/status"; }
mb() { echo "scale=1; $1 / 1024" | bc -l; }
