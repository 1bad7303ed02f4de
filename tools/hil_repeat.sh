#!/usr/bin/env bash
# The flakiness check of the hil tier: `ctest -L hil` N times in a row in BUILD_DIR, stopping at
# the first failure, with one busy loop at nice 19 keeping a core busy the whole time (anything
# else running, a compiler say, takes the core from it first). One line per run in LOG: exit
# status, seconds, load average.
#   tools/hil_repeat.sh [N=20] [BUILD_DIR=build/host-release] [LOG=build/hil-repeat.log]
set -uo pipefail
n=${1:-20}
dir=${2:-build/host-release}
log=${3:-build/hil-repeat.log}
: > "$log"
nice -n 19 bash -c 'while :; do :; done' &
hog=$!
trap 'kill "$hog"' EXIT
for i in $(seq 1 "$n"); do
  s=$(date +%s)
  ctest --test-dir "$dir" -L hil --output-on-failure > "$log.$i" 2>&1
  rc=$?
  echo "run $i: exit $rc, $(( $(date +%s) - s )) s, load $(cut -d' ' -f1-3 /proc/loadavg), $(grep -E 'tests passed' "$log.$i" | tail -1)" | tee -a "$log"
  [ $rc = 0 ] || { echo "run $i failed: $log.$i"; exit 1; }
done
echo "$n runs in a row passed" | tee -a "$log"
