#!/usr/bin/env bash
# One socketcan test's verdict from the shared guest run (guest_batch.sh, the socketcan_guest
# fixture): prints what the command printed there and exits with its status (77, SKIPPED,
# passes through). No result at all is a failure: the batch did not reach the command.
#   guest_result.sh OUT NAME
set -uo pipefail
out=$1 name=$2
if [ ! -f "$out/$name.rc" ]; then
  echo "FAIL: no result for $name in $out (the socketcan_guest fixture did not run it)"
  exit 1
fi
echo "($name ran in: $(cat "$out/where" 2>/dev/null || echo unknown))"
cat "$out/$name.log"
exit "$(cat "$out/$name.rc")"
