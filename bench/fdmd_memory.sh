#!/usr/bin/env bash
# fdmd's memory: the resident set (VmRSS) of an idle fdmd serving one simulated FDM 1600, then
# its peak (VmHWM) and resident set while it slices and streams the thesis' two demo parts one
# after the other, sampled every 200 ms, with the time each build took at 250000 baud. The
# target is under 30 MB idle.
#
# Usage: bench/fdmd_memory.sh
# Needs build/bin/{fdmd,fdm-sim,fdmctl}, curl and jq (apt-get install -y curl jq).
set -euo pipefail
cd "$(dirname "$0")/.."
for tool in build/bin/fdmd build/bin/fdm-sim build/bin/fdmctl curl jq; do
  command -v "$tool" >/dev/null || { echo "fdmd_memory: $tool not found" >&2; exit 1; }
done
work=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

build/bin/fdm-sim serve --link "$work/sim" --speed max >"$work/sim.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do [ -e "$work/sim" ] && break; sleep 0.05; done
cat >"$work/fdmd.conf" <<CONF
{"state_directory": "$work/state", "api": {"socket": "$work/api.sock"},
 "queue": {"require_plate_clear": false},
 "machines": [{"name": "sim", "device": "$work/sim", "profile": "p400-t12-270-70-raster",
               "envelope_mm": [254, 254, 254]}]}
CONF
build/bin/fdmd --config "$work/fdmd.conf" >"$work/fdmd.log" 2>&1 &
fdmd=$!
pids+=($fdmd)
api() { curl -sf --unix-socket "$work/api.sock" "$@"; }
for _ in $(seq 100); do api http://fdmd/v1/status >/dev/null 2>&1 && break; sleep 0.05; done
kb() { sed -n "s/^$1:[[:space:]]*\([0-9]*\) kB/\1/p" "/proc/$fdmd/status"; }

sleep 2
idle=$(kb VmRSS)
printf 'fdmd idle, one machine connected: VmRSS %.1f MB\n' "$(echo "$idle / 1024" | bc -l)"

for part in demo-a demo-b; do
  build/bin/fdmctl generate "$part" --out "$work/$part.stl" >/dev/null 2>&1
  hash=$(api -X POST --data-binary @"$work/$part.stl" -H 'Content-Type: application/octet-stream' \
    "http://fdmd/v1/parts?name=$part.stl" | jq -r .hash)
  id=$(api -X POST -H 'Content-Type: application/json' \
    -d "{\"name\": \"$part\", \"machine\": \"sim\", \"parts\": [{\"name\": \"$part.stl\", \"hash\": \"$hash\"}]}" \
    http://fdmd/v1/jobs | jq -r .id)
  start=$(date +%s.%N)
  max=0
  while :; do
    state=$(api "http://fdmd/v1/jobs/$id" | jq -r .state)
    rss=$(kb VmRSS)
    [ "$rss" -gt "$max" ] && max=$rss
    case $state in done) break ;; failed|cancelled|interrupted) echo "fdmd_memory: $part $state" >&2; exit 1 ;; esac
    sleep 0.2
  done
  end=$(date +%s.%N)
  commands=$(api "http://fdmd/v1/jobs/$id" | jq -r .checkpoint.command_index)
  printf '%s: sliced and built in %.1f s (%s commands); VmRSS at most %.1f MB while it ran\n' \
    "$part" "$(echo "$end - $start" | bc -l)" "$commands" "$(echo "$max / 1024" | bc -l)"
done
printf 'fdmd peak (VmHWM) over the run: %.1f MB\n' "$(echo "$(kb VmHWM) / 1024" | bc -l)"
