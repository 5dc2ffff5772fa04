#!/usr/bin/env bash
# fdmctl machines and fdmctl link as a user runs them. Usage: fdmctl_link_test.sh FDMCTL
set -u
fdmctl=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

source "$(dirname "$0")/../cli/cli_test_lib.sh"
# hex BYTES...: writes the bytes given in hex to stdout.
hex() { for b in "$@"; do printf "\\x$b"; done; }

# The frames of docs/PROTOCOL.md's test vectors.
hello="7e 13 01 00 00 46 44 4d 4c 01 00 04 03 02 01 00 00 00 00 00 00 00 00 00 0d ed 38 0c"
reply="7e 2e 81 00 00 46 44 4d 4c 01 00 01 04 03 02 01 40 00 f0 00 e8 03 00 00 00 00 00 00 00 \
00 00 00 00 00 00 00 00 00 00 00 00 07 46 44 4d 31 36 30 30 00 00 ce cd 64 62"
data="7e 25 02 00 00 01 07 02 00 8c 0a 01 03 fe 01 7f 00 04 f4 01 60 09 02 d0 0f a0 1f a0 1f 00 \
05 dc 05 8f 4e e0 b0 0f 06 fa 01 07 93 9f 32 55"

expect 0 "machines help" -- "$fdmctl" machines --help
contains "--scan"
expect 64 "machines without a mode" -- "$fdmctl" machines
expect 64 "machines unknown option" -- "$fdmctl" machines --bogus
expect 0 "machines scan" -- "$fdmctl" machines --scan
contains "USB serial adapters:"
expect 0 "machines scan json" -- "$fdmctl" machines --scan --json
contains '"devices": ['
contains '"usb_available":'
expect 66 "machine by unknown serial" -- "$fdmctl" machines --serial NO-SUCH-ADAPTER
contains "NO-SUCH-ADAPTER"

expect 0 "link help" -- "$fdmctl" link --help
contains "decode FILE"
expect 64 "link without subcommand" -- "$fdmctl" link
expect 64 "link unknown subcommand" -- "$fdmctl" link frobnicate
contains "unknown subcommand 'frobnicate'"
expect 64 "decode without file" -- "$fdmctl" link decode
expect 66 "decode missing file" -- "$fdmctl" link decode "$tmp/none.rec"
printf 'not a recording' > "$tmp/text.rec"
expect 65 "decode a file that is not a recording" -- "$fdmctl" link decode "$tmp/text.rec"
contains "not a link recording"

# A recording: HELLO at 0, HELLO_REPLY 1.5 ms later, DATA 1.5 ms after that.
{
  printf 'FDMLREC1'
  hex 00 00 1c $hello
  hex 01 dc 0b 37 $reply
  hex 00 dc 0b 2e $data
} > "$tmp/session.rec"
expect 0 "decode a recording" -- "$fdmctl" link decode "$tmp/session.rec"
contains "H>M HELLO v1.0 nonce=0x01020304 base=#0"
contains 'M>H HELLO_REPLY v1.0 accepted nonce=0x01020304 id="FDM1600" capacity=64'
contains "0.003000 H>M DATA first=#0 (7 commands, 37 bytes)"
contains "#1 SET_TEMPERATURE liquefier 270.0C wait"
contains "#3 ROAD width=0.500mm flow=2.400mm3/s (1.000,2.000) (3.000,2.000)"
contains "#4 TRAVEL (-5.000,126.000) speed=150.0mm/s"
contains "#6 END"
contains "host to machine: 2 frames, 0 CRC errors"
expect 0 "decode as json" -- "$fdmctl" link decode --json "$tmp/session.rec"
contains '"first_index": 0'
contains '"type": "HELLO_REPLY"'
contains '"commands": 7'

# The machine NAKs a gap and holds commands 9 to 11 beyond it (the vector of docs/PROTOCOL.md):
# the run is printed, in text and in JSON.
nak_held="7e 0a 83 07 00 03 00 3c 00 01 01 09 00 0c 00 a8 04 60 74"
{
  printf 'FDMLREC1'
  hex 00 00 1c $hello
  hex 01 dc 0b 37 $reply
  hex 00 dc 0b 2e $data
  hex 01 dc 0b 13 $nak_held
} > "$tmp/held.rec"
expect 0 "decode a NAK with a held run" -- "$fdmctl" link decode "$tmp/held.rec"
contains "M>H NAK received<#7 executed<#3 free=60 state=running held=#9..#11"
if "$fdmctl" link decode --json "$tmp/held.rec" 2>/dev/null | python3 -c '
import json, sys
d = json.load(sys.stdin)
nak = [f for f in d["frames"] if f["type"] == "NAK"]
assert len(nak) == 1 and nak[0]["held"] == [{"first_index": 9, "end_index": 12}], d["frames"]'; then
  passes=$((passes + 1))
else
  echo "FAIL: the JSON of a NAK does not list the run it holds"
  failures=$((failures + 1))
fi

# A raw capture with line noise and a corrupted copy of the frame before the good one.
{
  hex 11 22 7e 05
  hex $data | head -c 20
  hex $data
} > "$tmp/capture.bin"
expect 0 "decode a raw capture" -- "$fdmctl" link decode --raw "$tmp/capture.bin"
contains "DATA first=#0 (7 commands"
contains "host to machine: 1 frames"
{ head -c 20 "$tmp/session.rec"; printf '\x00\x00\x40'; } > "$tmp/short.rec"
expect 65 "decode a recording cut inside its first record" -- "$fdmctl" link decode "$tmp/short.rec"
contains "short.rec: the recording is cut short: record 1 at byte 8 declares 28 bytes"
contains "host to machine: 0 frames"

# What a crash leaves: the recording cut inside the DATA record. The frames before the cut are
# printed, the cut is reported with its byte offset and the time of the last whole record.
head -c 110 "$tmp/session.rec" > "$tmp/cut.rec"
expect 65 "decode a recording cut by a crash" -- "$fdmctl" link decode "$tmp/cut.rec"
contains "H>M HELLO v1.0 nonce=0x01020304 base=#0"
contains 'M>H HELLO_REPLY v1.0 accepted'
contains "cut.rec: the recording is cut short: record 3 at byte 98 declares 46 bytes, but the file \
ends 8 bytes into them, at byte 110; the last whole record, number 2, is at 0.001500 s; 2 frames \
were decoded before that, the last whole one at 0.001500 s"
contains "host to machine: 1 frames, 0 CRC errors, 0 resyncs, 0 bytes skipped, 8 bytes of an \
unfinished frame at the end"
if "$fdmctl" link decode --json "$tmp/cut.rec" 2>/dev/null | python3 -c '
import json, sys
d = json.load(sys.stdin)
assert [f["type"] for f in d["frames"]] == ["HELLO", "HELLO_REPLY"], d["frames"]
assert d["complete"] is False and "at byte 110" in d["error"], d
assert d["host_to_machine"]["unfinished_bytes"] == 8, d'; then
  passes=$((passes + 1))
else
  echo "FAIL: the JSON of a cut recording is not a whole document with the frames and the cut"
  failures=$((failures + 1))
fi

# Endless input ends at once with a message, not at the 64 GiB limit: a recording's header is
# checked first, and a raw capture stops after 1 MiB without a frame.
expect 65 "decode /dev/zero" -- timeout 5 "$fdmctl" link decode /dev/zero
contains 'not a link recording (it does not start with "FDMLREC1")'
expect 65 "decode /dev/zero raw" -- timeout 5 "$fdmctl" link decode --raw /dev/zero
contains "no link frame in the"
expect 65 "decode a header followed by zeros" -- \
  timeout 5 bash -c "{ printf FDMLREC1; cat /dev/zero; } | '$fdmctl' link decode /dev/stdin"
contains "record 1 at byte 8 is malformed: it holds no bytes"

echo "fdmctl_link_test: $passes passed, $failures failed"
[[ $failures -eq 0 ]]
