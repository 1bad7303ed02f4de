#!/usr/bin/env bash
# M4F code size of the CiA 402 boot by SDO (the firmware's DriveBootSequence and SDO client,
# with the abort-code names): cia402_boot_size/boot_probe.cpp calls every entry point the
# CiA 402 bus uses and is compiled with the cortex-m4f PIL images' flags; prints
# arm-none-eabi-size of the object and its sections (code, strings). The PIL image itself holds
# the same code whether or not a scenario boots by SDO (Cia402DriveBus chooses at run time), so
# an image with and one without boot tables are the same size.
#   tools/bench/cia402_boot_size.sh
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
arm-none-eabi-g++ -DEIGEN_MPL2_ONLY -DFJ_CAN_FD=0 -I"$root/firmware/include" -I"$root/hal/include" \
  -I"$root/hal/backends/cia402/include" -isystem /usr/include/eigen3 \
  -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -fno-exceptions -fno-rtti \
  -fno-threadsafe-statics -fno-use-cxa-atexit -ffunction-sections -fdata-sections -O3 -DNDEBUG \
  -fno-jump-tables -Wall -Wextra -Wconversion -Werror -std=c++20 \
  -c "$root/tools/bench/cia402_boot_size/boot_probe.cpp" -o "$out/boot_probe.o"
arm-none-eabi-size "$out/boot_probe.o"
arm-none-eabi-size -A "$out/boot_probe.o" | awk '
  $1 ~ /^\.text/ { code += $2 } $1 ~ /^\.rodata/ { ro += $2 }
  END { printf "code (.text*) %d B, constants and strings (.rodata*) %d B\n", code, ro }'
