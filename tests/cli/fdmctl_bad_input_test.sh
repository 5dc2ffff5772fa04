#!/usr/bin/env bash
# fdmctl given bad, endless, changing or oddly named input: it ends promptly with the exit code of
# the table in args.h and a message naming the problem, and never dies of a signal.
# Usage: fdmctl_bad_input_test.sh FDMCTL
set -u
fdmctl=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

source "$(dirname "$0")/cli_test_lib.sh"

# Endless input: refused after its first bytes, not after reading the 4 GiB limit.
expect 65 "info /dev/zero ends promptly" -- timeout 10 "$fdmctl" info /dev/zero
contains "/dev/zero: binary STL header declares 0 facets"
contains "goes on past them"
expect 65 "slice /dev/zero ends promptly" -- timeout 10 "$fdmctl" slice /dev/zero
contains "/dev/zero: binary STL header declares 0 facets"
expect 65 "a piped header declaring more facets than the limit" -- timeout 10 bash -c \
  "{ head -c 80 /dev/zero; printf '\\xff\\xff\\xff\\xff'; cat /dev/zero; } | '$fdmctl' info /dev/stdin"
contains "declares 4294967295 facets (214748364834 bytes), more than the limit of 4 GiB"
# Piped STL, binary and ASCII, reads like the file itself.
expect 0 "generate sphere" -- "$fdmctl" generate sphere --facets 2000 --out "$tmp/s.stl"
expect 0 "generate ASCII block" -- "$fdmctl" generate block --ascii --out "$tmp/b.stl"
expect 0 "piped binary STL" -- bash -c "cat '$tmp/s.stl' | '$fdmctl' info /dev/stdin"
contains "binary STL"
contains "watertight yes"
expect 0 "piped ASCII STL" -- bash -c "cat '$tmp/b.stl' | '$fdmctl' info /dev/stdin"
contains "ascii STL"
contains "12 read"
head -c 1000 "$tmp/s.stl" > "$tmp/short.stl"
expect 65 "piped truncated binary STL" -- bash -c "cat '$tmp/short.stl' | '$fdmctl' info /dev/stdin"
contains "truncated"

# Exit codes by meaning (args.h): 64 a wrong flag or value, 65 malformed input data, 66 an input
# that does not exist or cannot be read, 74 an output that cannot be written.
printf 'solid e\nendsolid e\n' > "$tmp/empty-solid.stl"
expect 0 "info of a facet-less file warns" -- "$fdmctl" info "$tmp/empty-solid.stl"
contains "warning: the mesh has no facets"
expect 65 "slice of a facet-less file is a data error" -- "$fdmctl" slice "$tmp/empty-solid.stl"
contains "empty-solid.stl: the part has no facets"
printf 'solid d\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 0\nvertex 1 1 1\nendloop\nendfacet\nendsolid d\n' > "$tmp/degenerate.stl"
expect 65 "slice of a part whose facets are all degenerate" -- "$fdmctl" slice "$tmp/degenerate.stl"
contains "degenerate.stl: the part has no facets"
expect 65 "slice of a part outside the envelope" -- "$fdmctl" slice "$tmp/s.stl" --place 250mm,0mm
contains "outside the envelope 0 .. 254.000mm"
expect 65 "info of a binary STL with a wrong count" -- "$fdmctl" info "$tmp/short.stl"
contains "truncated"
expect 64 "a length flag without its unit" -- "$fdmctl" slice "$tmp/s.stl" --gap 1
contains "--gap: length '1' has no unit"
expect 64 "an unknown flag" -- "$fdmctl" slice "$tmp/s.stl" --frobnicate
expect 64 "generate without its required --out" -- "$fdmctl" generate block
contains "option --out FILE is required"
expect 0 "generate --help needs no --out" -- "$fdmctl" generate --help
contains "Usage: fdmctl generate SHAPE --out FILE [OPTIONS]"
contains "--out FILE            the STL file to write (required)"
expect 0 "slice --help shows the defaults it uses" -- "$fdmctl" slice --help
contains "--l-max LENGTH        thick slab height L_max (default 0.03in)"
contains "--thicknesses LIST    calibrated thin layers (default 0.005in,0.0075in,0.015in)"
expect 66 "info of a directory" -- "$fdmctl" info "$tmp"
contains "$tmp: is a directory, not a file"
expect 66 "slice of a missing file" -- "$fdmctl" slice "$tmp/missing.stl"
contains "$tmp/missing.stl: cannot open: No such file"
expect 74 "slice --out below a regular file" -- "$fdmctl" slice "$tmp/s.stl" --out "$tmp/s.stl/out"
contains "$tmp/s.stl/out"
expect 74 "generate --out in a missing directory" -- "$fdmctl" generate block --out "$tmp/no/such/b.stl"
contains "$tmp/no/such/b.stl"

# Counts that input controls are bounded, and the message gives the bound (instead of running for
# minutes or dying of std::bad_alloc).
expect 64 "a uniform thickness of a ten-millionth of an inch" -- timeout 10 \
  "$fdmctl" slice "$tmp/s.stl" --uniform-thickness 0.0000001in
contains "the uniform thickness 1e-07in cuts L_max 0.03000in into 300000 layers; at most 64"
expect 64 "slabs so thin the build has millions of layers" -- timeout 10 \
  "$fdmctl" slice "$tmp/s.stl" --l-max 0.00001in --l-min 0.00001in --thicknesses 0.00001in \
  --uniform-thickness 0.00001in
contains "which is 78741 layers of 1e-05in; at most 20000 layers are supported"
expect 64 "generate --facets past the bound" -- "$fdmctl" generate sphere --facets 30000000 \
  --out "$tmp/x.stl"
contains "--facets: '30000000' is not a whole number from 1 to 20000000"
expect 64 "generate a torus whose segments square past the bound" -- timeout 10 \
  "$fdmctl" generate torus --segments 100000 --out "$tmp/x.stl"
contains "a torus of 100000 segments has 10000000000 facets; at most 20000000"
[[ ! -e "$tmp/x.stl" ]] && passes=$((passes + 1)) || { echo "FAIL: refused generate wrote a file"; failures=$((failures + 1)); }

# Generated coordinates stay finite numbers a float holds.
expect 64 "generate --size 1e300mm" -- "$fdmctl" generate sphere --size 1e300mm --out "$tmp/x.stl"
contains "--size: 1e300mm is more than the largest generated size, 1000000mm"
expect 64 "generate --size 1e-300mm" -- "$fdmctl" generate block --size 1e-300mm --out "$tmp/x.stl"
contains "--size: 1e-300mm is less than the smallest generated size, 0.001mm"
expect 0 "generate the largest size" -- "$fdmctl" generate torus --size 1000000mm --units in \
  --out "$tmp/huge.stl"
expect 0 "info of the largest size" -- "$fdmctl" info "$tmp/huge.stl" --units in
contains "watertight yes"

# slice --out DIR is written whole or not at all: a rerun leaves no file of the earlier run, a
# run that fails leaves the earlier output as it was, and a folder no run wrote is refused.
listing() { (cd "$1" && find . -type f -print0 | sort -z | xargs -0 sha1sum); }
expect 0 "slice all methods into a folder" -- "$fdmctl" slice "$tmp/s.stl" --out "$tmp/out"
expect 0 "slice one method into the same folder" -- "$fdmctl" slice "$tmp/s.stl" --method local \
  --out "$tmp/out/"
if [[ -f "$tmp/out/local.ssl" && ! -e "$tmp/out/uniform.ssl" && ! -e "$tmp/out/uniform.layers" ]]; then
  passes=$((passes + 1))
else
  echo "FAIL: a rerun left files of the earlier run:"; ls "$tmp/out"; failures=$((failures + 1))
fi
before=$(listing "$tmp/out")
# A full disk: files may grow to 100 KiB only (SIGXFSZ ignored, so a write fails with EFBIG).
# The uniform method's files at 0.015in fit, the conventional method's SSL does not, so the run
# fails part way through.
expect 74 "slice that cannot write all its files" -- bash -c \
  "trap '' XFSZ; ulimit -f 100; exec '$fdmctl' slice '$tmp/s.stl' --method all \
   --uniform-thickness 0.015in --out '$tmp/out'"
contains "File too large"
# out_kept WHAT: the earlier output is as it was and no temporary folder is left.
out_kept() {
  if [[ "$(listing "$tmp/out")" == "$before" ]]; then passes=$((passes + 1)); else
    echo "FAIL: $1 changed the earlier output"; failures=$((failures + 1)); fi
  leftover=$(find "$tmp" -maxdepth 1 -name '.out.partial-*')
  if [[ -z "$leftover" ]]; then passes=$((passes + 1)); else
    echo "FAIL: $1 left $leftover"; failures=$((failures + 1)); fi
}
out_kept "a failed run"
# Ctrl-C: the job stops at its next layer or stage, exits 130 and writes nothing; the earlier
# output stays as it was. (Slicing and writing this sphere by all methods takes seconds.)
expect 0 "generate a part that takes seconds to slice" -- "$fdmctl" generate sphere --size 4in \
  --facets 60000 --out "$tmp/slow.stl"
interrupt 130 "slice interrupted by Ctrl-C" 1 -- "$fdmctl" slice "$tmp/slow.stl" --out "$tmp/out"
contains "cancelled"
out_kept "an interrupted run"
interrupt 130 "slice interrupted into a new folder" 1 -- "$fdmctl" slice "$tmp/slow.stl" \
  --out "$tmp/new-out"
if [[ ! -e "$tmp/new-out" ]]; then passes=$((passes + 1)); else
  echo "FAIL: an interrupted run wrote new-out"; failures=$((failures + 1)); fi
mkdir -p "$tmp/mine"; echo "notes" > "$tmp/mine/notes.txt"
expect 64 "slice into a folder that no run wrote" -- "$fdmctl" slice "$tmp/s.stl" --out "$tmp/mine"
contains "holds files that no earlier run wrote"
if [[ $(cat "$tmp/mine/notes.txt") == notes ]]; then passes=$((passes + 1)); else
  echo "FAIL: a refused run touched a folder it did not own"; failures=$((failures + 1)); fi

# Long paths reach every message and report whole (no fixed-size formatting buffers).
deep=$tmp
for i in $(seq 1 12); do deep=$deep/$(printf 'nested-folder-%02d-%0230d' "$i" 0); done
mkdir -p "$deep"
head -n -1 "$tmp/b.stl" > "$deep/part.stl"  # no 'endsolid': a warning that names the file
expect 0 "info of a part 3000 characters deep" -- "$fdmctl" info "$deep/part.stl"
contains "$deep/part.stl"$'\n'"  format"
contains "warning: $deep/part.stl:"
expect 0 "slice of a part 3000 characters deep into a folder beside it" -- \
  "$fdmctl" slice "$deep/part.stl" --method local --out "$deep/out"
contains "files written to $deep/out"
expect 66 "a missing part 3000 characters deep" -- "$fdmctl" info "$deep/part.stl/x"
contains "$deep/part.stl/x"

# A UTF-8 byte-order mark before 'solid' and a DOS ^Z after 'endsolid' are accepted.
{ printf '\xef\xbb\xbf'; cat "$tmp/b.stl"; printf '\x1a'; } > "$tmp/bom.stl"
expect 0 "ASCII STL with a byte-order mark and a final ^Z" -- "$fdmctl" info "$tmp/bom.stl"
contains "ascii STL"
contains "12 read"

# --json is valid UTF-8 whatever the bytes of a file name or a solid name: ill-formed sequences
# become U+FFFD.
odd=$tmp/part$'\xfc'.stl
sed $'s/^solid block/solid bl\xfcck/' "$tmp/b.stl" > "$odd"
expect_stdout 0 "info --json of an oddly named file" -- "$fdmctl" info --json "$odd"
json_ok "d['parts'][0]['source'].endswith('part\ufffd.stl') and d['parts'][0]['solid_names'] == ['bl\ufffdck']"
expect_stdout 66 "info --json of a missing oddly named file" -- "$fdmctl" info --json "$tmp/none"$'\xfc'.stl
json_ok "d['parts'][0]['source'].endswith('none\ufffd.stl') and 'No such file' in d['parts'][0]['error']"
expect_stdout 0 "slice --json of an oddly named file" -- "$fdmctl" slice --json --method local "$odd"
json_ok "d['parts'][0]['name'].endswith('part\ufffd.stl')"

# A file truncated or overwritten while it is read: an error naming the problem (65) or a
# consistent read (0), never a signal (a mapped file that shrinks raises SIGBUS).
expect 0 "generate a large sphere" -- "$fdmctl" generate sphere --size 50mm --facets 2000000 \
  --out "$tmp/large.stl"
for change in "truncate -s 1000" "dd if=/dev/zero bs=1M count=8 conv=notrunc status=none of="; do
  for delay in 0 0.02 0.05 0.1 0.2 0.4; do
    cp "$tmp/large.stl" "$tmp/changing.stl"
    "$fdmctl" info "$tmp/changing.stl" > "$tmp/changing.out" 2>&1 &
    reader=$!
    sleep "$delay"
    if [[ $change == truncate* ]]; then $change "$tmp/changing.stl"; else ${change}"$tmp/changing.stl"; fi
    wait "$reader"
    code=$?
    out=$(cat "$tmp/changing.out")
    if [[ $code -eq 0 ]]; then
      contains "2002224 facets"
    elif [[ $code -eq 65 ]]; then
      contains "$tmp/changing.stl: "
    else
      echo "FAIL: '$change' after ${delay}s while info reads: exit $code (wanted 0 or 65)"
      echo "$out" | head -5; failures=$((failures + 1))
    fi
  done
done

echo "fdmctl bad input: $passes passed, $failures failed"
[[ $failures -eq 0 ]]
