#!/usr/bin/env bash
# Builds the firmware-loop fuzz target (fuzz_firmware_loop.cpp: the whole receive path, frames,
# clocks and operator requests into composed FirmwareLoops) with clang's libFuzzer + ASan + UBSan
# and runs it for a fixed number of executions from a seed corpus made at test time: inputs
# converted from the candump logs of HIL runs in seeds/ (candump_to_corpus.py) and a few written
# here. ctest: exit 0 pass, 77 skip (clang or its libFuzzer runtime is not installed; the reason
# is printed), anything else fail. Under CI=true, where toolchain/setup.sh has installed clang
# and libclang-rt-14-dev, a missing one fails (exit 1).
# Usage: run_fuzz_loop.sh <source-root> <work-dir> [runs=1000000] [max_total_time_s=700]
# Env: FJ_FUZZ_CXX (default clang++), FJ_FUZZ_SEED (default 1: reproducible runs),
#      FJ_FUZZ_PYTHON (default python3).
# A failing input is left in <work-dir>/crash-*; replay it with
#   FJ_FUZZ_TRACE=1 <work-dir>/fuzz_firmware_loop <work-dir>/crash-...
set -euo pipefail

src=${1:?source root}
work=${2:?work dir}
runs=${3:-1000000}
max_time=${4:-700}
cxx=${FJ_FUZZ_CXX:-clang++}
seed=${FJ_FUZZ_SEED:-1}
py=${FJ_FUZZ_PYTHON:-python3}
here=$src/tests/protocol

. "$(dirname "$0")/fuzz_common.sh"

fuzz_probe "(is libclang-rt-14-dev installed?)"
command -v "$py" >/dev/null 2>&1 || fuzz_missing "$py not found (the seed converter)"

# Built as the firmware is (-fno-exceptions -fno-rtti; UBSan's vptr check, which needs RTTI,
# is then off). For speed (1e6 inputs in 100 s here, 10,000/s): no coverage feedback from the
# arithmetic (Eigen, the laws and the arm model) or the harness's own code, whose branches say
# nothing about the receive path; and Eigen itself, fixed-size and heap-free, not instrumented
# by ASan and UBSan (its index checks, eigen_assert, stay on). Everything else is instrumented.
cat > "$work/coverage_ignore.txt" <<'EOF'
fun:_ZN5Eigen*
fun:_ZNK5Eigen*
fun:_ZN2fj21NonadaptiveController*
fun:_ZNK2fj21NonadaptiveController*
fun:_ZN2fj24PassivityBasedController*
fun:_ZNK2fj24PassivityBasedController*
fun:_ZN2fj13ModelBasedLaw*
fun:_ZNK2fj13ModelBasedLaw*
fun:_ZN2fj16TwoLinkPlanarArm*
fun:_ZNK2fj16TwoLinkPlanarArm*
fun:_ZN2fj3Jet*
fun:_ZNK2fj3Jet*
fun:_ZN12_GLOBAL__N_1*
fun:_ZNK12_GLOBAL__N_1*
EOF
echo 'src:/usr/include/eigen3/*' > "$work/sanitize_ignore.txt"

echo "fuzz-loop: compiling with $("$cxx" --version | head -1)"
"$cxx" -std=c++20 -g -O2 -fno-exceptions -fno-rtti -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
  -fsanitize-coverage-ignorelist="$work/coverage_ignore.txt" -fsanitize-ignorelist="$work/sanitize_ignore.txt" \
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wdouble-promotion -Werror \
  -I"$src/hal/include" -I"$src/hal/backends/odrive/include" -I"$src/hal/backends/cia402/include" -I"$src/firmware/include" -isystem /usr/include/eigen3 \
  "$here/fuzz_firmware_loop.cpp" -o "$work/fuzz_firmware_loop"

# The seed corpus, afresh every run (so a run depends only on the sources and the seed).
corpus=$work/corpus
rm -rf "$corpus"
mkdir -p "$corpus"
# Excerpts of fj-hil lockstep runs over vcan0 captured by candump (seeds/README.md), each with
# the header the run's configuration matches: protocol, law, stream, buses.
conv() { "$py" "$here/candump_to_corpus.py" "$here/seeds/$1.log" "$corpus" --windows 1 --window 64 \
           --max-bytes 1536 --name "$2" "${@:3}" > /dev/null; }
conv hil_cansimple_boot      cansimple_boot
conv hil_cansimple_boot      cansimple_boot_pbc_float --law 3 --buses 3 --bus-of-joint 2,0
conv hil_cansimple_run       cansimple_run --buses 3 --bus-of-joint 1,2
conv hil_cansimple_run       cansimple_run_float --law 2
conv hil_cia402_boot         cia402_boot --protocol cia402
conv hil_cia402_boot         cia402_boot_pbc --protocol cia402 --law 1 --buses 4 --bus-of-joint 3,1
conv hil_canfd_stream_boot   canfd_stream_boot --streamed
conv hil_canfd_stream_run    canfd_stream_run --streamed --buses 4 --bus-of-joint 0,2
conv hil_canfd_stream_run    canfd_stream_run_float --streamed --law 2
# Written here (the op bytes of fuzz_firmware_loop.cpp's header comment), one per protocol, law
# and reference. rig_*: eight rig periods (0xD7), a resume request, four periods, bus 0 bus-off
# for a tick (fault 304), a recovery request, eight periods. rig_stream_*: the rig's planner on
# (0xE3), sixteen periods, joint 0's link moved by 0.256 rad, eight periods.
for h in 0 1 2 3 4 5 6 7; do
  printf "\x0$h\x04\xd7\x41\xd3\x5a\x00\x42\xd7" > "$corpus/rig_$h"
  printf "\x0$(printf %x $((h | 8)))\x06\xe3\xd7\xd7\x90\x00\x01\xd7" > "$corpus/rig_stream_$h"
done
# A recovery requested before anything failed, then a drive's heartbeat lost in Run (only
# encoder and link frames for more than the 0.75 s limit: 0x84 then a 751-tick jump).
printf '\x00\x00\x42\xd3\x84\x12\xef\x84\x00\x00' > "$corpus/stale_recovery"

echo "fuzz-loop: running (runs=$runs, max_total_time=${max_time}s, seed=$seed, $(ls "$corpus" | wc -l) seeds)"
fuzz_run fuzz-loop "$work/fuzz_firmware_loop" 1536 "$corpus" "" "no crash and no invariant violation"
