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
expect 65 "decode a truncated recording" -- "$fdmctl" link decode "$tmp/short.rec"
contains "truncated"

echo "fdmctl_link_test: $passes passed, $failures failed"
[[ $failures -eq 0 ]]
