#!/usr/bin/env bash
# A float run reruns in float from its summary.json (the scalar is kept beside `params`, not in
# them), bit-identically. Host-release only: host-asan's fj-sim has no float runner.
set -euo pipefail
sim=$1
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$sim" --scenario paper-case1 --controller passivity_based --scalar float --duration 0.5 --out "$out/f"
"$sim" --scenario "$out/f/summary.json" --out "$out/g"
grep -q '"scalar": "float"' "$out/g/summary.json" || { echo "rerun from a float summary.json not in float"; exit 1; }
cmp "$out/f/trace.csv" "$out/g/trace.csv" || { echo "float rerun from summary.json differs"; exit 1; }
echo "float rerun ok"
