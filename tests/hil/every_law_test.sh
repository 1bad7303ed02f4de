#!/usr/bin/env bash
# The HIL tools build every law fj-sim has, on every arm fj-sim runs (no bus needed): for each
# law's <law>-paper scenario and the shipped 3- and 7-joint URDF arms, fj-controller composes the
# scenario's law and stops only at the interface (exit 1, "no CAN interface"), after the
# controller validated its configuration (on a kernel without CAN: "no SocketCAN support", the
# same step); fj-plant builds the URDF arms' rigs the same way. A
# scenario on four buses with one interface is refused (exit 2), naming the buses.
#   every_law_test.sh FJ_CONTROLLER FJ_PLANT
set -uo pipefail
ctl=$1; plant=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
expect() {  # expect RC PATTERN TOOL ARGS...: the tool exits RC and says PATTERN
  local rc_want=$1 pattern=$2; shift 2
  "$@" > "$out/log" 2>&1
  local rc=$?
  [ $rc -eq "$rc_want" ] || { echo "FAIL: $*: exit $rc, expected $rc_want ($(cat "$out/log"))"; exit 1; }
  grep -Eq -- "$pattern" "$out/log" || { echo "FAIL: $*: expected '$pattern' in: $(cat "$out/log")"; exit 1; }
}
# The interface step's refusal: no such interface, or (a kernel without CAN) no SocketCAN at all.
no_bus="no CAN interface 'fjnone0'|no SocketCAN support"
n=0
for sc in nonadaptive-paper adaptive-paper rigid_ct-paper motor_pd-paper singular_perturbation-paper \
          feedback_linearization-paper passivity_based-paper torque_feedback-paper adaptive_passivity-paper \
          three_joint-move three_joint-adaptive iiwa14-move iiwa14-adaptive; do
  expect 1 "$no_bus" "$ctl" --scenario "$sc" --mode lockstep --iface fjnone0 --out "$out/c"
  n=$((n + 1))
done
for sc in three_joint-move iiwa14-move; do
  expect 1 "$no_bus" "$plant" --scenario "$sc" --mode lockstep --iface fjnone0 --out "$out/p"
done
# Two more laws on the 7-joint arm (their gains default), through --scenario files.
for law in torque_feedback adaptive_passivity; do
  sed "s/^  type: passivity_based$/  type: $law/; /^  \(Lambda_per_s\|Kv_link_Nms_per_rad\|Kv_motor_Nms_per_rad\):/d" \
    "$(dirname "$0")/../../host_sim/scenarios/iiwa14-move.yaml" > "$out/iiwa14-$law.yaml"
  expect 1 "$no_bus" "$ctl" --scenario "$out/iiwa14-$law.yaml" --mode lockstep --iface fjnone0 --out "$out/c"
  n=$((n + 1))
done
for tool in "$ctl" "$plant"; do
  expect 2 "puts the joints on 4 buses, but --iface names 1 interface" "$tool" --scenario iiwa14-four-buses \
    --mode lockstep --iface vcan0 --out "$out/x"
done
# --boot-table (a CiA 402 boot table as fj-canopen-config writes it): read before the bus is
# opened; a CANSimple scenario, a malformed file and a missing node exit 2 and say why.
node() { echo '{"node_id": '"$1"', "identity": {"vendor_id": 1, "product_code": 2, "revision": 3}, "writes": [{"index": 24672, "subindex": 0, "size_bytes": 1, "value": 10}]}'; }
echo '{"format": "flexjoint-canopen-boot-table", "version": 1, "nodes": ['"$(node 1)"']}' > "$out/one.json"
echo '{"format": "flexjoint-canopen-boot-table", "version": 1, "nodes": ['"$(node 1), $(node 2)"']}' > "$out/two.json"
echo '{"format": ' > "$out/bad.json"
expect 1 "$no_bus" "$ctl" --scenario paper-case1-cia402 --boot-table "$out/two.json" --mode lockstep --iface fjnone0 --out "$out/c"
expect 2 "no table for node 2 \\(joint 2\\)" "$ctl" --scenario paper-case1-cia402 --boot-table "$out/one.json" --mode lockstep --iface fjnone0 --out "$out/c"
expect 2 "bad.json: not JSON" "$ctl" --scenario paper-case1-cia402 --boot-table "$out/bad.json" --mode lockstep --iface fjnone0 --out "$out/c"
expect 2 "--boot-table needs hardware.drive_protocol: cia402" "$ctl" --scenario paper-case1 --boot-table "$out/two.json" --mode lockstep --iface fjnone0 --out "$out/c"
echo "fj-controller composed $n scenarios (every law, the 3- and 7-joint arms) up to the bus; fj-plant the URDF arms; one interface for four buses refused"
