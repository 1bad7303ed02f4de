#!/usr/bin/env bash
# fj-sim's command line: writes the files with the required columns and keys, a run repeats
# bit-identically from its own summary.json, and bad options or files give one line and exit 2.
set -euo pipefail
sim=$1
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

"$sim" --scenario paper-case2 --duration 2 --out "$out/a"
head -1 "$out/a/trace.csv" | grep -q '^t,qld_1,qld_2,ql_1,ql_2,dql_1,dql_2,qm_1,qm_2,dqm_1,dqm_2,qmd_1,qmd_2,tau_1,tau_2,sl_1,sl_2,sm_1,sm_2,k,theta_hat_1,theta_hat_2,theta_hat_3,theta_hat_4,theta_hat_5,J_hat_1,J_hat_2,K_hat_1,K_hat_2' \
  || { echo "trace.csv header wrong: $(head -1 "$out/a/trace.csv")"; exit 1; }
rows=$(($(wc -l < "$out/a/trace.csv") - 1))
[ "$rows" -eq 2000 ] || { echo "expected 2000 rows, got $rows"; exit 1; }
for key in scenario controller duration_s rms_error_rad max_abs_error_rad max_abs_torque_Nm min_abs_k diverged params path; do
  grep -q "\"$key\"" "$out/a/summary.json" || { echo "summary.json lacks $key"; exit 1; }
done

"$sim" --scenario "$out/a/summary.json" --out "$out/b"
cmp "$out/a/trace.csv" "$out/b/trace.csv" || { echo "rerun from summary.json differs"; exit 1; }

# shellcheck source=../support/expect_error.sh
. "$(dirname "$0")/../support/expect_error.sh"
expect_error "no such scenario" --scenario does-not-exist
expect_error "scenario is required" --duration 3
expect_error "duration" --scenario paper-case1 --duration -1
printf 'name: x\nduration_s: 1\n' > "$out/broken.yaml"
expect_error "control: missing" --scenario "$out/broken.yaml"
echo "fj-sim CLI ok"
