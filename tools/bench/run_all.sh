#!/usr/bin/env bash
# Runs every benchmark against an already built host-release tree and collects them
# (called by `make bench`, which builds first and runs the cortex presets' bench tests).
# Env: BENCH_OUT (build/bench), BENCH_JITTER_S (30 s per cyclictest/fj-jitter run),
#      BENCH_RATES ("1000 10000"), BENCH_MIN_TIME (Google Benchmark --benchmark_min_time, 0.5),
#      BENCH_RUN_NAME (bench-<UTC date-time>), BENCH_LONG_S (86400: the float/double long run),
#      BENCH_SOAK_S (600: the lockstep HIL soak with random faults, ~15 min of wall time),
#      BENCH_FP_TRIALS (1000: free-space trials of the collision monitor on the iiwa, ~700 CPU-s).
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${BENCH_OUT:-build/bench}
jitter_s=${BENCH_JITTER_S:-30}
rates=${BENCH_RATES:-1000 10000}
min_time=${BENCH_MIN_TIME:-0.5}
run_name=${BENCH_RUN_NAME:-bench-$(date -u +%Y%m%dT%H%M%SZ)}
bin=build/host-release
load_start=$(cut -d' ' -f1-3 /proc/loadavg)
started=$(date -u +%Y-%m-%dT%H:%M:%SZ)
mkdir -p "$out/jitter" "$out/sim"

echo "== bench: micro-benchmarks (fj_bench)"
"$bin/tests/bench/fj_bench" --benchmark_min_time="$min_time" \
  --benchmark_out="$out/fj_bench.json" --benchmark_out_format=json

for r in $rates; do
  echo "== bench: jitter at $r Hz (cyclictest, fj-jitter, cyclictest; ${jitter_s} s each)"
  tools/bench/jitter_vs_cyclictest.sh "$r" "$jitter_s" "$out/jitter" "$bin/host_sim/fj-jitter"
done

echo "== bench: simulation speed (fj-sim)"
/usr/bin/python3 tools/bench/sim_speed.py --fj-sim "$bin/host_sim/fj-sim" --out "$out/sim"

echo "== bench: a day of paper-case1 in float and double (fj-sim --scalar; long_run.py)"
/usr/bin/python3 tools/bench/long_run.py --fj-sim "$bin/host_sim/fj-sim" --out "$out/long" \
  --duration "${BENCH_LONG_S:-86400}"

echo "== bench: a run from Python against the same run of fj-sim (python_cost.py)"
/usr/bin/python3 tools/bench/python_cost.py --fj-sim "$bin/host_sim/fj-sim" --python-dir "$bin/python" \
  --out "$out/python"

echo "== bench: the lockstep HIL soak, random faults (hil_soak.sh; ${BENCH_SOAK_S:-600} s at 1 kHz)"
tools/bench/hil_soak.sh --bin "$bin/host_sim" --out "$out/hil_soak" --duration "${BENCH_SOAK_S:-600}"

echo "== bench: the closed-loop identification proof, paper arm and iiwa (identify_proof.sh)"
tools/bench/identify_proof.sh --bin "$bin" --out "$out/identify"

echo "== bench: the collision monitor's false positives on the iiwa (interaction_false_positives.sh; ${BENCH_FP_TRIALS:-1000} trials)"
tools/bench/interaction_false_positives.sh --bin "$bin/host_sim" --out "$out/interaction" --trials "${BENCH_FP_TRIALS:-1000}"

echo "== bench: collect"
/usr/bin/python3 tools/bench/collect.py --dir "$out" --run-name "$run_name" --load-start "$load_start" \
  --started "$started"
