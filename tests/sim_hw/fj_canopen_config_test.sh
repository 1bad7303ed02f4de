#!/bin/sh
# fj-canopen-config on the shipped EDS and bus files (exit 0, the tables written; the committed
# header of the iiwa's bus current), then on broken
# inputs: each exits 2 with a message naming the object (or the line, or the key).
# Usage: fj_canopen_config_test.sh FJ_CANOPEN_CONFIG DRIVES_DIR
set -u
tool=$1
drives=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$tool" --bus "$drives/paper-case1-cia402.bus.yaml" --out "$tmp/t.json" --header "$tmp/t.hpp" >"$tmp/out" 2>"$tmp/err" ||
  fail "shipped EDS: exit $? ($(cat "$tmp/err"))"
n=$(grep -c '"index"' "$tmp/t.json")
[ "$n" = 60 ] || fail "expected 2 x 30 writes in the JSON, got $n"
grep -q 'kCanopenBootTables' "$tmp/t.hpp" || fail "no table in the header"

# The shipped bus files' committed headers (the PIL images boot from them) are what the tool
# writes today from the bus file and the EDS.
for bus in paper-case1-cia402:2 iiwa14-cia402:7; do
  name=${bus%:*}; count=${bus#*:}
  (cd "$drives" && "$tool" --bus "$name.bus.yaml" --header "$tmp/$name.hpp" >"$tmp/out" 2>"$tmp/err") ||
    fail "$name bus: exit $? ($(cat "$tmp/err"))"
  [ "$(grep -c 'fits the boot sequence (30 SDO writes' "$tmp/out")" = "$count" ] ||
    fail "$name bus: expected $count drives of 30 writes: $(cat "$tmp/out")"
  cmp "$tmp/$name.hpp" "$drives/$name.boot_tables.hpp" ||
    fail "host_sim/drives/$name.boot_tables.hpp differs from fj-canopen-config's output (regenerate: cd host_sim/drives && fj-canopen-config --bus $name.bus.yaml --header $name.boot_tables.hpp)"
done

# expect_refusal NAME EDS_FILE PATTERN [BUS]: exit 2, stderr matching PATTERN, no output file.
expect_refusal() {
  rm -f "$tmp/r.json"
  bus=${4:-$tmp/bus.yaml}
  printf 'nodes:\n  - {node_id: 1, rated_torque_mNm: 500}\n' >"$tmp/bus.yaml"
  "$tool" --eds "$2" --bus "$bus" --out "$tmp/r.json" >/dev/null 2>"$tmp/err"
  rc=$?
  [ $rc = 2 ] || fail "$1: exit $rc, expected 2"
  grep -q "$3" "$tmp/err" || fail "$1: stderr lacks '$3': $(cat "$tmp/err")"
  [ ! -e "$tmp/r.json" ] || fail "$1: a table was written"
}

# 0x6060 read-only in the EDS: the boot sequence writes it.
awk '/^\[6060\]/{s=1} s && /^AccessType=/{sub(/rw/,"ro"); s=0} {print}' "$drives/flexjoint_cia402_sim.eds" >"$tmp/ro.eds"
expect_refusal "read-only 0x6060" "$tmp/ro.eds" "EDS object 0x6060: AccessType=ro"
# 0x6076 without its section.
sed 's/^\[6076\]/[6O76]/' "$drives/flexjoint_cia402_sim.eds" >"$tmp/missing.eds"
expect_refusal "missing 0x6076" "$tmp/missing.eds" "EDS object 0x6076: listed in \[OptionalObjects\] but has no section"
# Not INI.
printf '[FileInfo]\nFileName=x.eds\nthis is not ini\n' >"$tmp/bad.eds"
expect_refusal "malformed" "$tmp/bad.eds" "line 3 is not INI"
# A wrong identity in the bus file.
printf 'nodes:\n  - {node_id: 1, identity: {product_code: 0x403}}\n' >"$tmp/id.yaml"
expect_refusal "identity" "$drives/flexjoint_cia402_sim.eds" "identity.product_code 0x403 differs" "$tmp/id.yaml"
# A typo in the bus file.
printf 'nodes:\n  - {node_id: 1, heartbeat: 100}\n' >"$tmp/typo.yaml"
expect_refusal "typo" "$drives/flexjoint_cia402_sim.eds" "nodes\[0\].heartbeat: unknown key" "$tmp/typo.yaml"
echo "fj-canopen-config: shipped EDS fits, 5 refusals named"
