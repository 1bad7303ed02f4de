#!/usr/bin/env bash
# The lockstep soak: paper-case1 (firmware path, CANSimple) with random faults (loss bursts,
# drive reboots, garbage frames; faults.random) and an operator that resumes from SafeStop and
# recovers from Fault after 0.1 s (operator:), run by fj-hil in lockstep over vcan0 and by
# fj-sim --path firmware on the same file; hil_soak_check.py compares them tick by tick.
#
#   hil_soak.sh [--phase all|run|check] [--bin DIR] [--out DIR] [--duration S]
#               [--interval MIN,MAX] [--seed N]
#
#   --phase run    make OUT/soak.yaml and run fj-hil (needs vcan0: call it where vcan0 is up,
#                  e.g. inside toolchain/with-vcan, as tests/hil/hil_runs.sh does)
#   --phase check  run fj-sim on OUT/soak.yaml and the checker (on the host)
#   --phase all    both, fj-hil through toolchain/with-vcan (default)
# Defaults: --bin build/host-release/host_sim, --out build/bench/hil_soak, --duration 600
# (env BENCH_SOAK_S), --interval 20,30 (seconds between faults), --seed 1.
# The lockstep tick costs about 1.3 ms of wall time in the emulated guest: 600 s take ~15 min.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
phase=all
bin=$root/build/host-release/host_sim
out=$root/build/bench/hil_soak
duration=${BENCH_SOAK_S:-600}
interval=20,30
seed=1
while [ $# -gt 0 ]; do
  case "$1" in
    --phase) phase=$2; shift 2 ;;
    --bin) bin=$(cd "$2" && pwd); shift 2 ;;
    --out) out=$2; shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    --interval) interval=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    *) echo "hil_soak.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
out=$(cd "$out" && pwd)
py=/usr/bin/python3

if [ "$phase" = run ] || [ "$phase" = all ]; then
  # The soak scenario: paper-case1 with a 1 s start blend (a run restarted after a stop begins
  # at the arm's angles: the arm sagged at zero torque), the random faults and the operator.
  "$py" - "$root/host_sim/scenarios/paper-case1.yaml" "$out/soak.yaml" "$interval" "$seed" <<'PY'
import sys
src, dst, interval, seed = sys.argv[1:5]
lo, hi = interval.split(",")
s = open(src).read()
s = s.replace("name: paper-case1", "name: paper-case1-soak  # from paper-case1", 1)
s = s.replace("\nhardware:\n", "\nhardware:\n  start_blend_s: 1.0\n", 1)
s += ("faults:\n  random:\n    seed: %s\n    interval_s: [%s, %s]\n    loss_burst_s: 0.05\n"
      "    kinds: [loss_burst, drive_reboot, garbage_frames]\n"
      "operator:\n  resume_after_s: 0.1\n  recover_after_s: 0.1\n") % (seed, lo, hi)
open(dst, "w").write(s)
PY
  # A long wall-clock timeout per lockstep wait: the guest shares two cores with the host.
  hil=("$bin/fj-hil" --scenario "$out/soak.yaml" --mode lockstep --duration "$duration" --out "$out/hil"
       --lockstep-timeout 30)
  t0=$(date +%s)
  if [ "$phase" = all ]; then
    FJ_UML_TIMEOUT=${FJ_UML_TIMEOUT:-7200} "$root/toolchain/with-vcan" -- "${hil[@]}" > "$out/hil.log" 2>&1 || true
  else
    "${hil[@]}" > "$out/hil.log" 2>&1 || true
  fi
  echo "hil_soak: fj-hil --duration $duration: $(( $(date +%s) - t0 )) s wall ($(tail -c 300 "$out/hil.log" | tr '\n' ' '))"
fi

if [ "$phase" = check ] || [ "$phase" = all ]; then
  if [ ! -s "$out/hil/summary.json" ] || [ ! -s "$out/soak.yaml" ]; then
    echo "SKIPPED: no HIL soak run in $out (the guest could not start?)"
    exit 77
  fi
  "$bin/fj-sim" --scenario "$out/soak.yaml" --path firmware --duration "$duration" --out "$out/sim" > "$out/sim.log" 2>&1
  # Gaps are at most the interval's max: at least duration / max - 1 faults fall in the run.
  min_faults=$("$py" -c "import sys; d, hi = float(sys.argv[1]), float(sys.argv[2].split(',')[1]); print(max(1, int(d / hi) - 1))" "$duration" "$interval")
  "$py" "$root/tools/bench/hil_soak_check.py" --hil "$out/hil" --sim "$out/sim" --duration "$duration" \
    --min-faults "$min_faults" --result "$out/result.json"
fi
