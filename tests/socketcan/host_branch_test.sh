#!/usr/bin/env bash
# "The same tests pass directly on a host that has vcan0": run inside a QEMU guest (toolchain/vm-run),
# which is such a host (vcan0 up, no nesting), this calls toolchain/with-vcan exactly as ctest
# does on a host and checks that with-vcan took its direct branch and the test binary passed.
#   host_branch_test.sh WITH_VCAN TEST_BINARY [ARGS...]
set -uo pipefail
with_vcan=$1; shift
[ -e /sys/class/net/vcan0 ] || { echo "FAIL: no vcan0 on this machine (run it through vm-run --vcan vcan0)"; exit 1; }
err=$(mktemp)
FJ_WITH_VCAN= "$with_vcan" -- "$@" 2> "$err"
rc=$?
cat "$err" >&2
if ! grep -q "with-vcan: vcan0 is up on this machine: running directly" "$err"; then
  echo "FAIL: with-vcan did not take its direct branch"
  exit 1
fi
if grep -q "running in a .* guest" "$err"; then
  echo "FAIL: with-vcan started a guest although vcan0 is up"
  exit 1
fi
[ $rc -eq 0 ] || { echo "FAIL: $1 exited $rc through with-vcan's direct branch"; exit 1; }
echo "PASS: with-vcan ran $(basename "$1") directly on a machine with vcan0 up, and it passed"
