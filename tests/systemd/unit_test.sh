#!/usr/bin/env bash
# fdmd.service as systemd reads it. systemd-analyze verify finds no mistake in the build tree's
# unit (its ExecStart names the fdmd just built); the lines the daemon's notifications and
# signals depend on are there; and `systemd-analyze security --offline=true` rates its exposure
# at most LIMIT, with the figure docs/SYSTEMD.md records, so hardening cannot be lost unseen.
# Exits 77 (skipped) when systemd-analyze is missing or cannot load units here.
#
# usage: unit_test.sh SYSTEMD_ANALYZE UNIT LIMIT SYSTEMD_MD
set -u
analyze="$1"
unit="$2"
limit="$3"
doc="$4"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
skip() { echo "SKIP: $*"; exit 77; }

[ -n "$analyze" ] && [ -x "$analyze" ] || skip "systemd-analyze is not installed"
printf '[Service]\nType=oneshot\nExecStart=/bin/true\n' >"$dir/probe.service"
"$analyze" verify "$dir/probe.service" >"$dir/probe.out" 2>&1 ||
  skip "systemd-analyze verify cannot load units here: $(cat "$dir/probe.out")"
[ -f "$unit" ] || { echo "FAIL: $unit is missing"; exit 1; }

# verify checks the syntax of every line, the ExecStart and ExecReload commands, and the units
# named; anything it says about fdmd.service is a mistake.
binary="$(sed -n 's/^ExecStart=\([^ ]*\).*/\1/p' "$unit")"
[ -x "$binary" ] || fail "ExecStart names $binary, which is not built (build the fdmd target)"
"$analyze" verify "$unit" >"$dir/verify.out" 2>&1
rc=$?
[ "$rc" -eq 0 ] || fail "systemd-analyze verify exited $rc: $(cat "$dir/verify.out")"
grep -F "fdmd.service" "$dir/verify.out" && fail "systemd-analyze verify complains about the unit"

# What fdm_systemd and the daemon's signal handling assume of the unit.
for line in "Type=notify" "NotifyAccess=main" "WatchdogSec=30" 'ExecReload=/bin/kill -HUP $MAINPID' \
  "User=fdmd" "StateDirectory=fdmd" "RuntimeDirectory=fdmd" "ConfigurationDirectory=fdmd"; do
  grep -qxF -- "$line" "$unit" || fail "the unit lacks '$line'"
done
grep -qE "^ExecStart=/.*/fdmd --config /etc/fdmd/fdmd.conf$" "$unit" ||
  fail "ExecStart is not '<bindir>/fdmd --config /etc/fdmd/fdmd.conf'"

# The exposure score (0 safest, 10 unsafe), against the limit and the documented figure.
"$analyze" security --offline=true "$unit" >"$dir/security.out" 2>&1
rc=$?
[ "$rc" -eq 0 ] || fail "systemd-analyze security exited $rc: $(cat "$dir/security.out")"
score="$(sed -n 's/.*Overall exposure level for fdmd.service: \([0-9.]*\).*/\1/p' "$dir/security.out")"
if [ -z "$score" ]; then
  fail "no exposure level in: $(cat "$dir/security.out")"
else
  echo "exposure level of fdmd.service: $score (limit $limit)"
  awk -v s="$score" -v l="$limit" 'BEGIN { exit !(s <= l) }' ||
    fail "exposure $score is above $limit; what it no longer restricts:
$(grep '✗' "$dir/security.out")"
  grep -qF "Overall exposure level for fdmd.service: $score " "$doc" ||
    fail "docs/SYSTEMD.md does not record the exposure level $score"
fi

[ "$failures" -eq 0 ] && echo "fdmd.service: all passed"
exit "$((failures > 0))"
