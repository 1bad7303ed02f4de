#!/usr/bin/env bash
# The HIL runs, all in one boot of the UML guest (or directly on a host with vcan0): fj-plant and
# fj-controller on vcan0, one pair at a time, each run in its own directory under OUT:
#   clean/      20 s of the scenario, candump -L recording (clean/run.log) -> no loss, tracking
#   silence/    bus silence at 2 s (0.1 s; 0.35 s in the guest)                               -> SafeStop, fault 200
#   reboot/     drive 0 reboots at 1 s, --auto-recover 1.5                 -> Fault, then Run again
#   drop/       --drop-rate 0.02 (seeded)                                  -> losses counted
#   malformed/  cansend of a 4-byte Get_Encoder_Estimates (DLC must be 8)  -> rejected, counted
#   latency/    --latency-us 0.4 period added to every frame               -> still Run, tracks as fj-sim with it
#   glitch/     link encoder 0 jumps a quarter turn for 3 frames at 2 s    -> SafeStop, fault 202
#   sigint/     SIGINT to fj-controller 3 s into a 30 s run                 -> clean exit, drives idle
# The checks are in check_hil.py (on the host, afterwards). This script fails only when a tool
# fails (nonzero exit, missing files).
#   hil_runs.sh BIN_DIR SCENARIO_DIR OUT
set -uo pipefail
bin=$1; scen_dir=$2; out=$3
rm -rf "$out"; mkdir -p "$out"

# Inside the UML guest a system call costs ~60-200 us (measured, see docs/hil.md), and the
# SocketCAN backend makes ~10 per received frame; at 1 kHz the controller's tick alone takes
# longer than its period. There the runs use paper-case1 at 100 Hz (plant_substeps scaled to keep
# the 0.1 ms RK4 step, estimator bandwidth scaled to the rate), feedback stale only after 200 ms
# and heartbeats lost after 500 ms (the guest's processes were measured to stall for up to
# ~60 ms, ~200 ms before fj-plant advanced one period per wake),
# and let an overrun skip up to 1000 periods before SafeStop; fj-sim runs the same file for the
# comparison. The silence lasts longer than the stale limit and shorter than the heartbeat one.
# On a host with vcan0 the runs use paper-case1 itself at 1 kHz with the loop's default limits.
scenario=$scen_dir/paper-case1.yaml
extra=()
if [ "${FJ_IN_UML:-0}" = 1 ]; then
  /usr/bin/python3 - "$scenario" "$out/scenario.yaml" <<'PY'
import sys
s = open(sys.argv[1]).read()
s = s.replace('name: paper-case1', 'name: paper-case1-guest100hz')
s = s.replace('period_s: 0.001', 'period_s: 0.01').replace('plant_substeps: 10', 'plant_substeps: 100')
s = s.replace('hardware:\n', 'hardware:\n  estimator_bandwidth_rad_s: 50\n  stale_after_ticks: 20\n'
              '  heartbeat_timeout_ticks: 50\n')
open(sys.argv[2], 'w').write(s)
PY
  extra=(--max-missed-ticks 1000)
  silence_for=0.35
  latency_us=4000
  echo "guest" > "$out/where"
else
  cp "$scenario" "$out/scenario.yaml"
  silence_for=0.1
  latency_us=400
  echo "host" > "$out/where"
fi
sc=$out/scenario.yaml
status=0

# run NAME DURATION_S [plant options...] -- [controller options...]
run() {
  local name=$1 dur=$2; shift 2
  local popts=() copts=()
  while [ $# -gt 0 ] && [ "$1" != -- ]; do popts+=("$1"); shift; done
  [ $# -gt 0 ] && shift
  copts=("$@")
  local d=$out/$name; mkdir -p "$d"
  "$bin/fj-plant" --iface vcan0 --scenario "$sc" --out "$d" "${popts[@]}" 2> "$d/plant.err" &
  local plant=$!
  local dump=""
  # candump at the same SCHED_FIFO priority as the tools where permitted: at normal priority it
  # starved in the guest and lost ~20 % of the frames (its socket buffer overflowed).
  if [ "$name" = clean ]; then
    if chrt -f 80 true 2>/dev/null; then chrt -f 80 candump -L vcan0 > "$d/run.log" & dump=$!
    else candump -L vcan0 > "$d/run.log" & dump=$!; fi
  fi
  if [ "$name" = malformed ]; then
    ( sleep 1.5; cansend vcan0 009#00000000 ) &
  fi
  sleep 0.2
  if [ "$name" = sigint ]; then
    "$bin/fj-controller" --iface vcan0 --scenario "$sc" --duration "$dur" --out "$d" "${extra[@]}" \
        "${copts[@]}" 2> "$d/controller.err" &
    local ctl=$!
    sleep 3; kill -INT "$ctl"; wait "$ctl"
  else
    "$bin/fj-controller" --iface vcan0 --scenario "$sc" --duration "$dur" --out "$d" "${extra[@]}" \
        "${copts[@]}" 2> "$d/controller.err"
  fi
  local rc=$?
  # The plant keeps running a little, so it receives the controller's parting frames (zero
  # torque, idle) and its summary shows the state the drives were left in.
  sleep 0.5
  kill -TERM "$plant"; wait "$plant"; local prc=$?
  if [ -n "$dump" ]; then sleep 0.1; kill -INT "$dump"; wait "$dump"; fi
  wait
  echo "$name: fj-controller exit $rc, fj-plant exit $prc"
  if [ $rc -ne 0 ] || [ $prc -ne 0 ] || [ ! -s "$d/summary.json" ] || [ ! -s "$d/plant_summary.json" ]; then
    echo "$name: FAILED (controller stderr: $(head -c 300 "$d/controller.err"); plant stderr: $(head -c 300 "$d/plant.err"))"
    status=1
  fi
}

run clean 20
run silence 5 --silence-at 2 --silence-for "$silence_for"
run reboot 8 --reboot-drive 0 --reboot-at 1 -- --auto-recover 1.5
run drop 6 --drop-rate 0.02 --seed 7
run malformed 4
run latency 8 --latency-us "$latency_us"
run glitch 5 --glitch-encoder 0 --glitch-at 2 --glitch-frames 3
run sigint 30
exit $status
