#!/usr/bin/env bash
# An unattended run of fdmd, as overnight: one simulated FDM 1600 with a plate sensor on a noisy
# line (bit errors 1e-5, 0.1 % of bytes dropped) that is unplugged for half a second every
# 97 s, and jobs submitted one after the other for MINUTES. After each job the simulated
# operator takes the part off, and the plate sensor alone lets the next one start. At the end:
# the jobs built, the commands the machine executed against the commands of those jobs (they
# must be equal: nothing lost, nothing executed twice), the link's counters, and fdmd's resident
# memory after the first job and at the end (it must not grow with the hours).
#
# Usage: bench/fdmd_soak.sh [MINUTES]   (default 10)
# Needs build/bin/{fdmd,fdm-sim,fdmctl}, curl, jq, bc and python3. Fails when a command was lost
# or executed twice, when a job fails, or when fdmd grew by more than 8 MB after its first job.
minutes=${1:-10}
source "$(dirname "$0")/fdmd_bench_lib.sh"
bench_setup fdmd_soak curl jq python3 bc

faults=()
for ((t = 97; t < minutes * 60; t += 97)); do faults+=(--fault "disconnect@${t}s+500ms"); done
bench_start_sim --speed max --plate-sensor --bit-error-rate 1e-5 --drop-rate 1e-3 "${faults[@]}"
bench_start_fdmd '"require_plate_clear": true, "plate_sensor_confirms_clear": true'
sim_ctl() {
  python3 - "$work/sim.ctl" "$1" <<'PY'
import json, socket, sys
s = socket.socket(socket.AF_UNIX)
s.connect(sys.argv[1])
s.sendall(sys.argv[2].encode() + b"\n")
print(s.makefile().readline().strip())
PY
}

build/bin/fdmctl generate sphere --size 15mm --facets 400 --out "$work/part.stl" >/dev/null 2>&1
hash=$(api -X POST --data-binary @"$work/part.stl" -H 'Content-Type: application/octet-stream' \
  "http://fdmd/v1/parts?name=part.stl" | jq -r .hash)

end=$((SECONDS + minutes * 60))
jobs=0
commands=0
rss_first=0
while ((SECONDS < end)); do
  id=$(api -X POST -H 'Content-Type: application/json' \
    -d "{\"name\": \"soak\", \"machine\": \"sim\", \"parts\": [{\"name\": \"part.stl\", \"hash\": \"$hash\"}]}" \
    http://fdmd/v1/jobs | jq -r .id)
  while :; do
    state=$(api "http://fdmd/v1/jobs/$id" | jq -r .state)
    case $state in
      done) break ;;
      failed | cancelled | interrupted)
        echo "fdmd_soak: job $id is $state:" >&2
        api "http://fdmd/v1/jobs/$id" | jq -r '.events[] | "  \(.to): \(.reason)"' >&2
        exit 1 ;;
    esac
    sleep 0.2
  done
  jobs=$((jobs + 1))
  commands=$((commands + $(api "http://fdmd/v1/jobs/$id" | jq -r .checkpoint.command_index)))
  ((jobs == 1)) && rss_first=$(kb VmRSS)
  # The operator takes the part off; the sensor says so and fdmd confirms the plate by itself.
  sim_ctl '{"op": "plate-clear"}' | jq -e .ok >/dev/null
done

executed=$(sim_ctl '{"op": "status"}' | jq -r .status.commands_executed)
machine=$(api http://fdmd/v1/machines/sim)
printf 'fdmd_soak: %d min, %d jobs built, each after the plate sensor reported the part taken off\n' \
  "$minutes" "$jobs"
printf 'commands of the jobs built: %d; executed by the machine: %d\n' "$commands" "$executed"
echo "$machine" | jq -r '.link_stats | "link: \(.frames_tx) frames sent, \(.retransmitted_frames) retransmitted, \(.crc_errors) CRC errors, \(.link_losses) link losses, \(.handshakes) handshakes"'
sim_ctl '{"op": "status"}' | jq -r '.status | "line: \(.bits_flipped) bits flipped, \(.bytes_dropped) bytes dropped, \(.disconnects) disconnects"'
printf 'fdmd VmRSS after the first job %s MB, at the end %s MB, peak (VmHWM) %s MB\n' \
  "$(mb "$rss_first")" "$(mb "$(kb VmRSS)")" "$(mb "$(kb VmHWM)")"
if [[ $commands -ne $executed ]]; then
  echo "fdmd_soak: FAILED: the machine executed $executed commands for jobs of $commands" >&2
  exit 1
fi
if (($(kb VmRSS) > rss_first + 8192)); then
  echo "fdmd_soak: FAILED: fdmd grew from $(mb "$rss_first") MB to $(mb "$(kb VmRSS)") MB" >&2
  exit 1
fi
