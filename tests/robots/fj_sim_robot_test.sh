#!/usr/bin/env bash
# fj-sim on serial arms from a URDF: the shipped 3- and 7-joint scenarios
# track with the laws that have proofs, every controller runs on the 7-joint arm, a scenario
# rerun from its summary.json (which names the URDF) is bit-identical, `--robot FILE.urdf`
# replaces the robot, and a robot whose joint count the scenario does not match is refused
# (exit 2, one line naming the key). A joint count the build does not instantiate
# (FJ_SERIAL_CHAIN_DOFS, comma-separated in BUILT_DOFS) is refused with the option to set.
#   fj_sim_robot_test.sh FJ_SIM ROBOT_DIR BUILT_DOFS
set -euo pipefail
sim=$1
robots=$2
built_dofs=$3
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# summary FILE EXPR: evaluates a Python expression on summary.json's object `s`.
check() {
  python3 - "$1" "$2" "$3" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
ok = eval(sys.argv[2])
print(f"{sys.argv[3]}: diverged {s['diverged']}, max rms {max(s['rms_error_rad']):.3g} rad, "
      f"max |e| {max(s['max_abs_error_rad']):.3g} rad -> {'ok' if ok else 'FAILED'}")
sys.exit(0 if ok else 1)
PY
}

# Laws with proofs, gains by the rule of docs/derivation_passivity.md. Measured (3 s move, 2 s
# hold, rms over the whole 5 s): iiwa14 passivity_based at most 9.6e-6 rad on a joint,
# torque_feedback 2.4e-5; three_joint 1.8e-6 and 7.1e-6.
"$sim" --scenario iiwa14-move --out "$out/i-pbc"
check "$out/i-pbc/summary.json" "not s['diverged'] and max(s['rms_error_rad']) < 3e-5" "iiwa14 passivity_based"
"$sim" --scenario iiwa14-move --controller torque_feedback --out "$out/i-tf"
check "$out/i-tf/summary.json" "not s['diverged'] and max(s['rms_error_rad']) < 1e-4" "iiwa14 torque_feedback"
"$sim" --scenario three_joint-move --out "$out/t-pbc"
check "$out/t-pbc/summary.json" "not s['diverged'] and max(s['rms_error_rad']) < 1e-5" "three_joint passivity_based"
# The paper's nonadaptive law with its Section 5 gains (measured: 2.8e-4 and 1.1e-4 rad).
for a in iiwa14 three_joint; do
  "$sim" --scenario $a-nonadaptive --out "$out/$a-na"
  check "$out/$a-na/summary.json" "not s['diverged'] and max(s['rms_error_rad']) < 1e-3" "$a nonadaptive"
done
# Every baseline runs to the end or stops on its divergence threshold, and says which.
for c in rigid_ct motor_pd singular_perturbation feedback_linearization; do
  "$sim" --scenario iiwa14-move --controller $c --duration 2 --out "$out/i-$c"
  check "$out/i-$c/summary.json" "s['controller'] == '$c' and (not s['diverged'] or 'divergence_threshold' in s['diverged_reason'])" "iiwa14 $c"
done
# The resolved scenario names its URDF and reruns bit for bit; --robot with the same file too.
grep -q '"urdf": ".*lbr_iiwa14.urdf"' "$out/i-pbc/summary.json" || { echo "summary does not name the URDF"; exit 1; }
"$sim" --scenario "$out/i-pbc/summary.json" --out "$out/i-pbc2"
cmp "$out/i-pbc/trace.csv" "$out/i-pbc2/trace.csv" || { echo "rerun from summary.json differs"; exit 1; }
"$sim" --scenario three_joint-move --robot "$robots/three_joint_arm.urdf" --out "$out/t-robot"
cmp "$out/t-pbc/trace.csv" "$out/t-robot/trace.csv" || { echo "--robot with the scenario's own URDF differs"; exit 1; }

# shellcheck source=../support/expect_error.sh
. "$(dirname "$0")/../support/expect_error.sh"
expect_error "motor_inertia_kgm2: expected 7 numbers, got 2 (one per joint of" \
  --scenario paper-case1 --robot "$robots/lbr_iiwa14.urdf"
expect_error "expected 3 numbers, got 7" --scenario iiwa14-move --robot "$robots/three_joint_arm.urdf"
expect_error "no such file" --scenario iiwa14-move --robot /nonexistent.urdf
# A 2-joint arm (the 3-joint one with its elbow fixed, the scenario's lists cut to 2): it runs
# where the build instantiates 2 joints, and is refused with the option to set where not.
sed 's/<joint name="elbow" type="revolute">/<joint name="elbow" type="fixed">/' \
  "$robots/three_joint_arm.urdf" > "$out/two_joint_arm.urdf"
/usr/bin/python3 - "$robots/../scenarios/three_joint-move.yaml" "$out/two_joint.yaml" <<'PY'
import sys, yaml
sc = yaml.safe_load(open(sys.argv[1]))
def cut(node):
    if isinstance(node, dict): return {k: cut(v) for k, v in node.items()}
    if isinstance(node, list) and len(node) == 3: return node[:2]
    return node
sc = cut(sc)
sc["name"] = "two_joint-move"
yaml.safe_dump(sc, open(sys.argv[2], "w"))
PY
if [[ ",$built_dofs," == *",2,"* ]]; then
  "$sim" --scenario "$out/two_joint.yaml" --robot "$out/two_joint_arm.urdf" --duration 1 --out "$out/two"
  check "$out/two/summary.json" "not s['diverged']" "two_joint (built)"
else
  expect_error "a serial chain of 2 joints, but this build.s fj-sim runs chains of these joint counts only: ${built_dofs//,/, } .* -DFJ_SERIAL_CHAIN_DOFS=" \
    --scenario "$out/two_joint.yaml" --robot "$out/two_joint_arm.urdf" --duration 1
fi
# Serial chains run on the firmware path too (the ideal wire here; iiwa14-four-buses and
# multi_bus_test.py put the 7 joints on serialised buses).
"$sim" --scenario iiwa14-move --path firmware --duration 1 --out "$out/i-fw"
check "$out/i-fw/summary.json" "not s['diverged'] and s['firmware']['final_state'] == 'Run'" "iiwa14 firmware path"
echo "fj-sim on serial arms ok"
