#!/usr/bin/env bash
# The closed-loop identification proof at full size (docs/identification.md), on the paper's arm
# and on the 7-joint iiwa: fj-excite's excitation run on the firmware path (CiA 402, 2^17-count
# encoders, 500 us latency, 1 % loss) by a controller whose model is 30 % off, fj-identify on the
# log as the encoders and drives count it, then each parameter against the truth and tracking on
# a validation trajectory with the identified model against the exact one.
# Usage: tools/bench/identify_proof.sh [--bin build/host-release] [--out build/bench/identify]
#        [--exact-positions] (the log's angles exact, to measure what the encoders' counts cost)
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=build/host-release
out=build/bench/identify
quantise=()
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --exact-positions) quantise=(--exact-positions); shift ;;
    *) echo "identify_proof.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
here=tools/bench/identify_proof
hs=$bin/host_sim
proof=$bin/tests/identify/fj-identify-proof
delay=0.0005   # the bus latency: the commanded torque acts this much later
mkdir -p "$out"

# arm, fj-excite options, excitation template, validation scenario, truth URDF option,
# fj-identify's friction option
run_arm() {
  local arm=$1 urdf=$2 excite_opts=$3 template=$4 validation=$5 truth=$6 friction=$7
  local d=$out/$arm
  mkdir -p "$d"
  echo "== identify proof: $arm: fj-excite"
  # shellcheck disable=SC2086
  "$hs/fj-excite" --robot "$urdf" --period 10 --harmonics 5 $excite_opts --out "$d/trajectory.yaml" > "$d/fj-excite.json"
  echo "== identify proof: $arm: the excitation on the firmware path"
  "$proof" excite --template "$template" --trajectory "$d/trajectory.yaml" --out "$d" $truth "${quantise[@]}"
  echo "== identify proof: $arm: fj-identify"
  "$hs/fj-identify" --robot "$d/prior.urdf" --log "$d/log.csv" --out "$d/id" --torque-delay-s $delay $friction | tee "$d/fj-identify.txt"
  echo "== identify proof: $arm: check and track"
  "$proof" check --scenario "$d/excite.yaml" --identified "$d/id" --log "$d/log.csv" --validation "$validation" \
    --torque-delay-s $delay --out "$d/proof.json" $truth $friction | tee "$d/table.md"
  echo "== identify proof: $arm: track with the regression's values where not identified"
  "$proof" check --scenario "$d/excite.yaml" --identified "$d/id" --log "$d/log.csv" --validation "$validation" \
    --torque-delay-s $delay --out "$d/proof_regression.json" $truth $friction --regression-model | tee "$d/table_regression.md"
}

run_arm paper host_sim/robots/paper_arm.urdf \
  "--q0-rad 1,1.2 --max-effort-Nm 18 --motor-inertia-kgm2 0.1,0.05 --stiffness-Nm-per-rad 100,80" \
  $here/paper-excite.yaml host_sim/scenarios/passivity_based-paper.yaml "--truth-urdf host_sim/robots/paper_arm.urdf" ""
run_arm iiwa14 host_sim/robots/lbr_iiwa14.urdf \
  "--max-effort-Nm 45 --motor-inertia-kgm2 0.6,0.6,0.3,0.3,0.1,0.05,0.05 --stiffness-Nm-per-rad 5000,5000,3000,3000,1500,1000,1000" \
  $here/iiwa14-excite.yaml host_sim/scenarios/iiwa14-four-buses.yaml "" --link-friction
