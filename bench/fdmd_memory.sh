#!/usr/bin/env bash
# fdmd's memory: the resident set (VmRSS) of an idle fdmd serving one simulated FDM 1600, then
# its peak (VmHWM) and resident set while it slices and streams the thesis' two demo parts one
# after the other, sampled every 200 ms, with the time each build took at 250000 baud. The
# target is under 30 MB idle.
#
# Usage: bench/fdmd_memory.sh
# Needs build/bin/{fdmd,fdm-sim,fdmctl}, curl, jq and bc (apt-get install -y curl jq bc).
source "$(dirname "$0")/fdmd_bench_lib.sh"
bench_setup fdmd_memory curl jq bc
bench_start_sim --speed max
bench_start_fdmd '"require_plate_clear": false'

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
