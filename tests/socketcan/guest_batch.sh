#!/usr/bin/env bash
# The socketcan tier's bus work in one go, for one guest boot (toolchain/with-vcan runs this
# where vcan0 and vcan1 are up: directly on a host that has them, else in one QEMU guest; a
# boot under load costs 20-30 s, and the tier used to boot five). Runs each line of BATCH, in
# order: NAME, a tab, then the command's words separated by tabs; writes OUT/NAME.log (stdout and
# stderr) and OUT/NAME.rc (its exit status). guest_result.sh reports one of them as a ctest test.
# Exit 0 once every line has run (their verdicts are in the .rc files); 1 when BATCH is unreadable.
#   guest_batch.sh OUT BATCH
set -uo pipefail
out=$1 batch=$2
rm -rf "$out"; mkdir -p "$out"
[ -r "$batch" ] || { echo "guest_batch: cannot read $batch"; exit 1; }
if [ "${FJ_IN_UML:-0}" = 1 ]; then echo "guest ${FJ_GUEST:-uml}" > "$out/where"; else echo host > "$out/where"; fi
while IFS=$'\t' read -r -a words; do
  [ ${#words[@]} -ge 2 ] || continue
  name=${words[0]}
  t0=$(date +%s.%N)
  "${words[@]:1}" > "$out/$name.log" 2>&1 < /dev/null
  rc=$?
  echo "$rc" > "$out/$name.rc"
  printf '%s: exit %d (%.1f s)\n' "$name" "$rc" "$(echo "$(date +%s.%N) - $t0" | bc)"
done < "$batch"
exit 0
