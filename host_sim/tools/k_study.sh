#!/usr/bin/env bash
# The k study of docs/reproduction.md: both paper cases with k(0) in {1, 3, 10} and with the naive
# Euler discretisation of k' = g/k instead of the energy form, on the direct path (the law
# itself, no torque limit). Prints a Markdown table.
# Usage: host_sim/tools/k_study.sh [FJ_SIM] [OUT_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
sim=${1:-$here/build/host-release/host_sim/fj-sim}
out=${2:-$here/build/k_study}
mkdir -p "$out"
echo "| case | k(0) | k integration | rms e_l [rad] (last 5 s) | max abs tau [N m] | min abs k | k=0 events | diverged |"
echo "|---|---|---|---|---|---|---|---|"
for case in paper-case1 paper-case2; do
  for variant in "1 energy" "3 energy" "10 energy" "1 euler"; do
    set -- $variant
    k0=$1 integ=$2
    f="$out/$case-k$k0-$integ.yaml"
    sed -e "s/^  k0: .*/  k0: $k0/" -e "s/^  k_integration: .*/  k_integration: $integ/" \
      "$here/host_sim/scenarios/$case.yaml" > "$f"
    "$sim" --scenario "$f" --path direct --out "$out/$case-k$k0-$integ" >/dev/null
    /usr/bin/python3 - "$out/$case-k$k0-$integ/summary.json" "$case" "$k0" "$integ" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
fmt = lambda v: "[" + ", ".join(f"{x:.3g}" for x in v) + "]"
div = "yes (" + s["diverged_reason"] + ")" if s["diverged"] else "no"
print(f"| {sys.argv[2]} | {sys.argv[3]} | {sys.argv[4]} | {fmt(s['rms_error_rad'])} | "
      f"{fmt(s['max_abs_torque_Nm'])} | {s['min_abs_k']:.2g} | {s['k_zero_events']} | {div} |")
PY
  done
done
