#!/usr/bin/env bash
# Loop jitter, ours and the field's reference side by side.
# Runs cyclictest (Debian rt-tests) right before and right after fj-jitter at the same interval,
# then prints the three side by side with the ratio fj-jitter / cyclictest (tools/bench/jitter_table.py).
# Usage: tools/bench/jitter_vs_cyclictest.sh RATE_HZ DURATION_S OUT_DIR [FJ_JITTER] [SCENARIO]
# cyclictest flags: -m -n -p 80 -i <period_us> -h 400 -D <dur> -q. Fallbacks, each recorded in
# OUT_DIR/cyclictest_<rate>_<when>.flags: rt-tests >= 2.x has no -n (clock_nanosleep is its
# only mode), so -n is dropped when refused; without permission for SCHED_FIFO, -p is dropped.
set -euo pipefail
rate_hz=$1
dur_s=$2
out=$3
fj_jitter=${4:-build/host-release/host_sim/fj-jitter}
scenario=${5:-paper-case1}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
interval_us=$(( 1000000 / rate_hz ))

run_cyclictest() {  # $1 = before|after
  local when=$1 base="$out/cyclictest_${rate_hz}_$1"
  if ! command -v cyclictest >/dev/null; then
    echo "cyclictest not installed (Debian rt-tests)" > "$base.flags"
    : > "$base.txt"
    echo "jitter: cyclictest not installed; no reference for $rate_hz Hz ($when)" >&2
    return 0
  fi
  local -a flags=(-m -n -p 80 -i "$interval_us" -h 400 -D "$dur_s" -q)
  local note=""
  local probe
  probe=$(cyclictest -n --help 2>&1 || true)  # captured first: grep -q on a pipe + pipefail misfires
  if grep -q "invalid option -- 'n'" <<< "$probe"; then
    flags=(-m -p 80 -i "$interval_us" -h 400 -D "$dur_s" -q)
    note="-n refused by this cyclictest (clock_nanosleep is its default); "
  fi
  if ! cyclictest "${flags[@]}" > "$base.txt" 2> "$base.err"; then
    local -a nop=()
    for f in "${flags[@]}"; do [ "$f" = "-p" ] && skip=1 && continue; [ "${skip:-0}" = 1 ] && skip=0 && continue; nop+=("$f"); done
    note+="-p 80 failed ($(head -c 200 "$base.err" | tr '\n' ' ')); ran without -p; "
    flags=("${nop[@]}")
    cyclictest "${flags[@]}" > "$base.txt" 2> "$base.err"
  fi
  echo "cyclictest ${flags[*]} ; ${note}" > "$base.flags"
  echo "jitter: cyclictest ${flags[*]} ($when) done" >&2
}

run_cyclictest before
"$fj_jitter" --scenario "$scenario" --rate-hz "$rate_hz" --duration-s "$dur_s" --histogram-us 400 \
  --out "$out/fj_jitter_${rate_hz}.json"
echo "jitter: fj-jitter at $rate_hz Hz done" >&2
run_cyclictest after
/usr/bin/python3 "$here/jitter_table.py" --rate-hz "$rate_hz" --dir "$out" --out "$out/jitter_${rate_hz}.json"
