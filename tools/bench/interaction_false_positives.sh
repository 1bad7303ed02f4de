#!/usr/bin/env bash
# The collision monitor's false-positive goal on the iiwa (docs/interaction.md, "Thresholds from
# the error budget"): fj-sweep trials of iiwa14-free-space (iiwa14-move's move on the firmware
# path, nothing touching the arm, reaction none) with the monitor at K_O = 200 1/s.
#   1. The error budget: the largest |r| per joint with one error source at a time (2^14-count
#      link encoders; 500 us of CAN latency; +-10 % model mismatch; the loop's link-velocity
#      estimator instead of the encoder's reported velocity), then all of the sweep's at once
#      (+-10 %, 2^14 counts, 500 us) over --calibration trials of seed 1.
#   2. The check: --trials trials of seed 2 (not the calibration's) at the thresholds of
#      host_sim/scenarios/iiwa14-free-space.yaml, the ones the docs recommend; a trial with any
#      contact or collision event, or one that failed, counts as a false positive.
# Writes OUT/summary.json and OUT/summary.md (interaction_summary.py) and the sweeps' JSON lines.
# Usage: tools/bench/interaction_false_positives.sh [--bin build/host-release/host_sim]
#        [--out build/bench/interaction] [--trials 1000] [--calibration 200] [--jobs 2]
# Cost: about 0.55 CPU-s per 5 s trial, so the defaults take ~ 700 CPU-s.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=build/host-release/host_sim
out=build/bench/interaction
trials=1000
calibration=200
jobs=2
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --trials) trials=$2; shift 2 ;;
    --calibration) calibration=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    *) echo "interaction_false_positives.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
sweep=$bin/fj-sweep
scenario=iiwa14-free-space
mkdir -p "$out"
# Thresholds far above any residual: the budget runs measure r, they must not count events.
open=(--contact-threshold-Nm 1000 --collision-threshold-Nm 1000)

# name, trials, level, counts per rev, latency [us], seed, scenario, then more fj-sweep options
run() {
  local name=$1 n=$2 level=$3 counts=$4 latency=$5 seed=$6 sc=$7
  shift 7
  echo "== interaction: $name ($n trials, level $level, $counts counts, $latency us, seed $seed)"
  local shards=()
  local i
  for ((i = 0; i < jobs; i++)); do
    "$sweep" --scenarios "$sc" --levels "$level" --counts-per-rev "$counts" --latencies-us "$latency" \
      --losses 0 --trials-per-cell "$n" --seed "$seed" --shard "$i/$jobs" --out "$out/$name.$i.jsonl" "$@" &
    shards+=("$out/$name.$i.jsonl")
  done
  wait
  "$sweep" --merge "$out/$name.jsonl" "${shards[@]}"
  rm -f "${shards[@]}"
}

start=$(date +%s)
run budget_ideal 1 0 1048576 0 1 $scenario "${open[@]}"
run budget_quantisation 1 0 16384 0 1 $scenario "${open[@]}"
run budget_latency 1 0 1048576 500 1 $scenario "${open[@]}"
run budget_mismatch 50 0.1 1048576 0 1 $scenario "${open[@]}"
# The loop's tracking estimator for the link velocity (hardware.link_velocity: estimated).
estimated=$out/$scenario-estimated.yaml
sed -e 's/^  delay_compensation: predict/&\n  link_velocity: estimated/' -e "s/^name: $scenario/name: $scenario-estimated/" \
  host_sim/scenarios/$scenario.yaml > "$estimated"
run budget_estimator 1 0 16384 500 1 "$estimated" "${open[@]}"
run calibration "$calibration" 0.1 16384 500 1 $scenario "${open[@]}"
run check "$trials" 0.1 16384 500 2 $scenario --interaction
end=$(date +%s)

/usr/bin/python3 tools/bench/interaction_summary.py --dir "$out" --scenario host_sim/scenarios/$scenario.yaml \
  --wall-s $((end - start))
