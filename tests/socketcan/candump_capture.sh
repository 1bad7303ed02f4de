#!/usr/bin/env bash
# Inside a machine with IFACE up (toolchain/with-vcan runs it): records `candump -L IFACE` into
# LOG while sending each SPEC with `cansend`, in order, or while running COMMAND (--exec: its
# exit status must be 0; its stdout is kept in LOG.out). Exit 1 when IFACE is missing (with-vcan
# brings it up), candump never started listening or COMMAND failed; 77 (skipped) when candump or
# cansend is not installed, 1 for that too under CI=true (toolchain/setup.sh installs can-utils).
#   candump_capture.sh IFACE LOG SPEC...
#   candump_capture.sh IFACE LOG --exec COMMAND [ARGS...]
# With --exec, candump gets an 8 MiB receive buffer (raising net.core.rmem_max where allowed) and
# -d, so a burst from a lockstep run is not lost in a slow guest, and a loss shows in LOG.
set -uo pipefail
iface=$1 log=$2
shift 2
missing() {
  if [ "${CI:-}" = true ]; then echo "FAIL: $* (CI=true: nothing may be missing)"; exit 1; fi
  echo "SKIPPED: $*"; exit 77
}
for tool in candump cansend; do
  command -v $tool >/dev/null || missing "$tool not found (can-utils: bash toolchain/setup.sh)"
done
command -v stdbuf >/dev/null || missing "stdbuf not found (coreutils)"
[ -e "/sys/class/net/$iface" ] || { echo "FAIL: no $iface here (run through toolchain/with-vcan, which brings it up)"; exit 1; }

# Line-buffered so the log can be watched; a marker frame (id 0x7FE) is sent until it shows up,
# which proves candump is listening before the frames under test go out.
dump_opts=()
if [ "${1:-}" = --exec ]; then
  sysctl -qw net.core.rmem_max=8388608 2>/dev/null || true
  dump_opts=(-r 8388608)
fi
stdbuf -oL candump -L "${dump_opts[@]}" "$iface" >"$log" &
dump=$!
trap 'kill $dump 2>/dev/null' EXIT
for _ in $(seq 100); do
  cansend "$iface" 7FE#F1E2
  sleep 0.1
  grep -q '7FE#F1E2' "$log" && break
done
grep -q '7FE#F1E2' "$log" || { echo "FAIL: candump never logged the marker frame"; exit 1; }
if [ "${1:-}" = --exec ]; then
  shift
  "$@" > "$log.out" || { echo "FAIL: $* exited $? ($(head -c 400 "$log.out"))"; exit 1; }
  set --
else
  for spec in "$@"; do
    cansend "$iface" "$spec" || { echo "FAIL: cansend $iface $spec"; exit 1; }
  done
fi
# An end marker (id 0x7FD), polled for as the start marker: once candump has logged it, it has
# logged every frame before it (one socket, in order).
for _ in $(seq 100); do
  grep -q '7FD#E1D2' "$log" && break
  cansend "$iface" 7FD#E1D2
  sleep 0.1
done
grep -q '7FD#E1D2' "$log" || { echo "FAIL: candump never logged the end marker frame"; exit 1; }
kill -INT $dump
wait $dump 2>/dev/null
trap - EXIT
echo "captured on $iface into $log"
