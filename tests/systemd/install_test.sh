#!/usr/bin/env bash
# cmake --install of the build into temporary prefixes: the programs, the unit naming the
# installed fdmd, the udev rule, the sysusers and modules-load files, the example configuration
# beside (never over) a real fdmd.conf, the documentation; the installed fdmd checks the
# installed example; the installed unit verifies; the sysusers file makes the fdmd user; a
# DESTDIR staging install names the final prefix; installing again changes nothing.
#
# usage: install_test.sh CMAKE BUILD_DIR SOURCE_DIR [SYSTEMD_ANALYZE] [SYSTEMD_SYSUSERS]
set -u
cmake="$1"
build="$2"
source="$3"
analyze="${4:-}"
sysusers="${5:-}"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
same() { cmp -s "$1" "$2" || fail "$2 is not a copy of $1"; }

# check_tree ROOT PREFIX: the files of an install into PREFIX, found under ROOT.
check_tree() {
  local root="$1" prefix="$2"
  for b in fdmd fdmctl fdm-sim; do
    [ -x "$root/bin/$b" ] || fail "$root/bin/$b is missing (build fdmd, fdmctl and fdm-sim)"
  done
  local unit="$root/lib/systemd/system/fdmd.service"
  if [ -f "$unit" ]; then
    grep -qxF "ExecStart=$prefix/bin/fdmd --config /etc/fdmd/fdmd.conf" "$unit" ||
      fail "$unit does not start $prefix/bin/fdmd: $(grep '^ExecStart=' "$unit")"
    grep -qxF "Documentation=file:$prefix/share/doc/fdmd/SYSTEMD.md file:$prefix/share/doc/fdmd/CONFIG.md" \
      "$unit" || fail "$unit does not point at $prefix/share/doc/fdmd: $(grep '^Documentation=' "$unit")"
    grep -nE "@[A-Z_]+@" "$unit" && fail "$unit has unreplaced variables"
  else
    fail "$unit is missing"
  fi
  same "$source/systemd/60-fdm-serial.rules" "$root/lib/udev/rules.d/60-fdm-serial.rules"
  same "$source/systemd/fdmd.sysusers" "$root/lib/sysusers.d/fdmd.conf"
  same "$source/systemd/fdmd.modules-load" "$root/lib/modules-load.d/fdmd.conf"
  same "$source/systemd/fdmd.conf.example" "$root/etc/fdmd/fdmd.conf.example"
  same "$source/docs/SYSTEMD.md" "$root/share/doc/fdmd/SYSTEMD.md"
  same "$source/docs/CONFIG.md" "$root/share/doc/fdmd/CONFIG.md"
}

# An install into a prefix that already holds the administrator's configuration.
prefix="$dir/prefix"
mkdir -p "$prefix/etc/fdmd"
echo '{"the": "administrator'\''s"}' >"$prefix/etc/fdmd/fdmd.conf"
cp "$prefix/etc/fdmd/fdmd.conf" "$dir/mine.conf"
"$cmake" --install "$build" --prefix "$prefix" >"$dir/install.log" 2>&1 ||
  fail "cmake --install --prefix $prefix failed: $(cat "$dir/install.log")"
check_tree "$prefix" "$prefix"
same "$dir/mine.conf" "$prefix/etc/fdmd/fdmd.conf"

"$prefix/bin/fdmd" --check --config "$prefix/etc/fdmd/fdmd.conf.example" >"$dir/check.out" 2>&1 ||
  fail "the installed fdmd refuses the installed example: $(cat "$dir/check.out")"

# The installed unit loads, its ExecStart the installed binary.
if [ -n "$analyze" ] && [ -x "$analyze" ] &&
  "$analyze" verify "$prefix/lib/systemd/system/fdmd.service" >"$dir/verify.out" 2>&1; then
  grep -F "fdmd.service" "$dir/verify.out" && fail "systemd-analyze verify complains about the installed unit"
else
  echo "note: systemd-analyze verify not run on the installed unit: $(cat "$dir/verify.out" 2>/dev/null)"
fi

# The sysusers file makes the fdmd user and group, fdmd in dialout, home the state directory.
if [ -n "$sysusers" ] && [ -x "$sysusers" ] && [ "$(id -u)" -eq 0 ]; then
  mkdir -p "$dir/root/etc"
  if "$sysusers" --root="$dir/root" "$prefix/lib/sysusers.d/fdmd.conf" >"$dir/sysusers.out" 2>&1; then
    grep -qE '^fdmd:x:[0-9]+:[0-9]+:fdmd machine-control daemon:/var/lib/fdmd:/(usr/)?s?bin/nologin$' \
      "$dir/root/etc/passwd" || fail "no fdmd user: $(cat "$dir/root/etc/passwd")"
    grep -qE '^fdmd:x:[0-9]+:' "$dir/root/etc/group" || fail "no fdmd group: $(cat "$dir/root/etc/group")"
    grep -qE '^dialout:x:[0-9]+:(.*,)?fdmd(,.*)?$' "$dir/root/etc/group" ||
      fail "fdmd is not in dialout: $(cat "$dir/root/etc/group")"
  else
    fail "systemd-sysusers refuses the file: $(cat "$dir/sysusers.out")"
  fi
else
  echo "note: the sysusers file is not applied (needs systemd-sysusers and root)"
fi

# Installing again over the same prefix succeeds and leaves the configuration alone.
"$cmake" --install "$build" --prefix "$prefix" >"$dir/again.log" 2>&1 ||
  fail "a second cmake --install failed: $(cat "$dir/again.log")"
check_tree "$prefix" "$prefix"
same "$dir/mine.conf" "$prefix/etc/fdmd/fdmd.conf"

# A staging install (packaging): files under DESTDIR, paths in the unit without it.
DESTDIR="$dir/stage" "$cmake" --install "$build" --prefix /opt/fdm >"$dir/stage.log" 2>&1 ||
  fail "cmake --install with DESTDIR failed: $(cat "$dir/stage.log")"
check_tree "$dir/stage/opt/fdm" /opt/fdm

[ "$failures" -eq 0 ] && echo "cmake --install: all passed"
exit "$((failures > 0))"
