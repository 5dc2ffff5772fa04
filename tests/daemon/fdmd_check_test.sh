#!/usr/bin/env bash
# fdmd --check as a user runs it: the example configuration passes with a summary, a broken one
# lists every mistake with file, line and key and exits 78, usage errors exit 64 and an
# unreadable file 66; the complete file of docs/CONFIG.md passes.
set -u
fdmd="$1"
example="$2"
config_doc="$3"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# expect STATUS COMMAND...: runs COMMAND, output to $dir/out and $dir/err, checks the status.
expect() {
  local want="$1"; shift
  "$@" >"$dir/out" 2>"$dir/err"
  local got=$?
  [ "$got" -eq "$want" ] || fail "$* exited $got, wanted $want; stderr: $(cat "$dir/err")"
}
contains() { grep -qF -- "$2" "$dir/$1" || fail "$1 lacks '$2': $(cat "$dir/$1")"; }

expect 0 "$fdmd" --check --config "$example"
contains out "state directory   /var/lib/fdmd"
contains out "p400: usb-serial:A6008isP at 250000 baud"

# The complete file of docs/CONFIG.md is a good one.
# --check reads its token file: missing, then too short, then good.
sed -n '/^## A complete file/,$p' "$config_doc" | sed -n 's/^    //p' |
  sed "s|/etc/fdmd/api-token|$dir/api-token|" >"$dir/doc.conf"
expect 78 "$fdmd" --check --config "$dir/doc.conf"
contains err "$dir/api-token: cannot open"
echo short >"$dir/api-token"
expect 78 "$fdmd" --check --config "$dir/doc.conf"
contains err "the API token must be at least 16 bytes (it has 5)"
echo "0123456789abcdef0123" >"$dir/api-token"
expect 0 "$fdmd" --check --config "$dir/doc.conf"
contains out "api tcp           loopback port 8765, bearer token in $dir/api-token"
contains out "default start not before 02:00 local"
contains out "sim: /dev/pts/3 at 115200 baud"

expect 0 "$fdmd" --help
contains out "usage: fdmd [--config FILE]"
expect 0 "$fdmd" --version
contains out "fdmd "
# Serving needs a configuration that can be read, too.
expect 66 "$fdmd" --config "$dir/missing.conf"
contains err "missing.conf"
expect 64 "$fdmd" --check --config
expect 64 "$fdmd" --serve
contains err "unknown argument '--serve'"
expect 66 "$fdmd" --check --config "$dir/missing.conf"
contains err "missing.conf"

cat >"$dir/bad.conf" <<'CONF'
{
  "state_directory": "state",
  "api": {"socket": "api.sock"},
  "machines": [
    {"name": "a", "device": "/dev/ttyUSB0", "profile": "p", "envelope_mm": [1, 2, 3]},
    {"name": "a", "device": "/dev/ttyUSB1", "baud": 12345, "profile": "p",
     "envelope_mm": [1, 2, 3]}
  ],
  "colour": "blue"
}
CONF
expect 78 "$fdmd" --check --config="$dir/bad.conf"
contains err "$dir/bad.conf:6: machines[1].baud: 12345 is not a supported rate"
contains err "$dir/bad.conf:6: machines[1].name: 'a' is already the name of machines[0]"
contains err "$dir/bad.conf:9: colour: unknown key"
[ "$(wc -l <"$dir/err")" -eq 3 ] || fail "wanted 3 mistakes: $(cat "$dir/err")"
[ -s "$dir/out" ] && fail "a failed check printed a summary"

# A profile the built-in defaults do not know, without a calibration database; then a database
# that is not there.
cat >"$dir/profile.conf" <<CONF
{"state_directory": "$dir/state", "api": {"socket": "$dir/api.sock"},
 "machines": [{"name": "m", "device": "/dev/ttyUSB0", "profile": "abs-fine",
               "envelope_mm": [100, 100, 100]}]}
CONF
expect 78 "$fdmd" --check --config "$dir/profile.conf"
contains err "machine 'm': profile 'abs-fine': no calibration_db is configured"
sed -i "s|\"state_directory\"|\"calibration_db\": \"$dir/none.sqlite\", \"state_directory\"|" \
  "$dir/profile.conf"
expect 78 "$fdmd" --check --config "$dir/profile.conf"
contains err "none.sqlite"
contains out "calibration       $dir/none.sqlite"

[ "$failures" -eq 0 ] && echo "fdmd --check: all passed"
exit "$((failures > 0))"
