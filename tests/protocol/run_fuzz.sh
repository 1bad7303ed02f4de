#!/usr/bin/env bash
# Builds the frame-decoder fuzz target with clang's libFuzzer + ASan + UBSan and runs it for a
# bounded number of iterations. ctest: exit 0 pass, 77 skip (clang or its libFuzzer runtime is
# not installed; the reason is printed), anything else fail. Under CI=true, where
# toolchain/setup.sh has installed clang and libclang-rt-14-dev, a missing one fails (exit 1).
# Usage: run_fuzz.sh <source-root> <work-dir> [runs=200000] [max_total_time_s=60]
# Env: FJ_FUZZ_CXX (default clang++), FJ_FUZZ_SEED (default 1: reproducible runs).
set -euo pipefail

src=${1:?source root}
work=${2:?work dir}
runs=${3:-200000}
max_time=${4:-60}
cxx=${FJ_FUZZ_CXX:-clang++}
seed=${FJ_FUZZ_SEED:-1}

. "$(dirname "$0")/fuzz_common.sh"

mkdir -p "$work/corpus"
fuzz_probe "(is libclang-rt-14-dev installed?)"

# Every HAL and protocol header, as the firmware builds them, under clang's strict warnings too
# (the main build checks them with g++).
echo "fuzz: clang syntax check of the HAL and protocol headers (-fno-exceptions -fno-rtti)"
"$cxx" -std=c++20 -fsyntax-only -fno-exceptions -fno-rtti \
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wdouble-promotion -Werror \
  -I"$src/hal/include" -I"$src/hal/backends/odrive/include" -I"$src/hal/backends/cia402/include" -I"$src/firmware/include" -isystem /usr/include/eigen3 \
  "$src/tests/protocol/firmware_flags_check.cpp"

echo "fuzz: compiling with $("$cxx" --version | head -1)"
"$cxx" -std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wdouble-promotion -Werror \
  -I"$src/hal/include" -I"$src/tests/support" -I"$src/hal/backends/odrive/include" -I"$src/hal/backends/cia402/include" -I"$src/firmware/include" -isystem /usr/include/eigen3 \
  "$src/tests/protocol/fuzz_frame_decoder.cpp" -o "$work/fuzz_frame_decoder"

# Seeds: one valid frame of each kind, in the input layout of the target
# (id u32 LE, flags, dlc, 8 data bytes).
seed_frame() { printf "$2" > "$work/corpus/seed_$1"; }
seed_frame heartbeat  '\x21\x00\x00\x00\x00\x08\x00\x00\x00\x00\x08\x00\x00\x80'
seed_frame estimates  '\x09\x00\x00\x00\x00\x08\x00\x00\x20\xc0\x00\x00\x20\x3e'
seed_frame torque     '\x2e\x00\x00\x00\x00\x04\x00\x00\x80\x3f\x00\x00\x00\x00'
seed_frame axis_state '\x07\x00\x00\x00\x00\x04\x08\x00\x00\x00\x00\x00\x00\x00'
seed_frame estop      '\x02\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00'
seed_frame clear      '\x38\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00'
seed_frame link0      '\x01\x04\x00\x00\x00\x08\x10\x00\x00\x00\xe8\x03\x07\x00'
seed_frame link1      '\x21\x04\x00\x00\x00\x08\xff\x3f\x00\x00\x18\xfc\xff\x00'
seed_frame waypoint0  '\xd0\x06\x00\x00\x00\x08\x07\x00\x00\x00\x00\x00\xc0\x3f'
seed_frame waypoint1  '\xd1\x06\x00\x00\x00\x08\x07\x00\x00\x00\x9a\x99\x99\x3f'
seed_frame tpdo1_1    '\x81\x01\x00\x00\x00\x04\x37\x02\x0c\xfe\x00\x00\x00\x00'
seed_frame tpdo2_2    '\x82\x02\x00\x00\x00\x08\x00\x00\x02\x00\x00\xf8\xff\xff'
seed_frame hb_cia1    '\x01\x07\x00\x00\x00\x01\x05\x00\x00\x00\x00\x00\x00\x00'

echo "fuzz: running (runs=$runs, max_total_time=${max_time}s, seed=$seed)"
fuzz_run fuzz "$work/fuzz_frame_decoder" 32 "$work/corpus" "" "no crash and no invariant violation"
