#!/usr/bin/env bash
# Captures the candump excerpts in this directory: short fj-hil lockstep runs over vcan0 (through
# toolchain/with-vcan: here, or in its QEMU guest) recorded by tests/socketcan/candump_capture.sh,
# then cut to the ticks each seed needs (README.md). Writes into OUT (default: a temporary
# directory) and, with --install, copies the excerpts over the ones here.
#   seeds/capture.sh BUILD_DIR [OUT] [--install]
# BUILD_DIR holds host_sim/fj-hil (e.g. build/host-release).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
src=$(cd "$here/../../.." && pwd)
build=$(cd "${1:?build dir with host_sim/fj-hil}" && pwd)
out=${2:-$(mktemp -d)}
install=${3:-}
mkdir -p "$out"
if [ "${FJ_SEEDS_IN_GUEST:-0}" != 1 ]; then
  FJ_SEEDS_IN_GUEST=1 "$src/toolchain/with-vcan" --iface vcan0 -- "$0" "$build" "$out"
else
  # paper-case1, its CiA 402 twin, and the streamed one with the link encoders on CAN FD (as
  # tests/hil/hil_runs.sh makes its canfd variant); 0.2 s of Run after the boot.
  variant() {
    /usr/bin/python3 - "$src/host_sim/scenarios/$2.yaml" "$out/$1.yaml" "$3" <<'PY'
import sys
s = open(sys.argv[1]).read()
s = s.replace("hardware:\n", "hardware:\n" + sys.argv[3].replace("\\n", "\n"), 1)
open(sys.argv[2], "w").write(s)
PY
  }
  variant cansimple paper-case1 ''
  variant cia402 paper-case1-cia402 ''
  variant canfd paper-case1-streamed '  link_encoder_frames: can_fd\n  bus_data_bitrate_bps: 5000000\n'
  for n in cansimple cia402 canfd; do
    "$src/tests/socketcan/candump_capture.sh" vcan0 "$out/$n.log" --exec "$build/host_sim/fj-hil" \
      --scenario "$out/$n.yaml" --duration 0.2 --out "$out/run-$n" --interface vcan0
  done
  exit 0
fi
# The lines after TICK_DONE(FIRST - 1) (from the start when FIRST is 0) up to TICK_DONE(LAST):
# fj-hil's REPORT 0x7F0, kind 0, carries the tick (host_sim/include/fj/sim/hil/lockstep.hpp).
excerpt() {
  /usr/bin/python3 - "$out/$1.log" "$2" "$3" > "$out/hil_$4.log" <<'PY'
import sys
log, first, last = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
lines = open(log).read().splitlines()
def done(line):
    if " 7F0#" not in line:
        return None
    d = bytes.fromhex(line.split("#")[1])
    return int.from_bytes(d[:4], "little") if len(d) == 6 and d[5] == 0 else None
start = 0
for i, l in enumerate(lines):
    k = done(l)
    if first > 0 and k == first - 1:
        start = i + 1
    if k == last:
        print("\n".join(lines[start:i + 1]))
        break
PY
}
excerpt cansimple 0 19 cansimple_boot
excerpt cansimple 98 119 cansimple_run
excerpt cia402 0 19 cia402_boot
excerpt canfd 0 19 canfd_stream_boot
excerpt canfd 99 123 canfd_stream_run
wc -l "$out"/hil_*.log
if [ "$install" = --install ]; then cp "$out"/hil_*.log "$here/"; fi
