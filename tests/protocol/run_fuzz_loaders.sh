#!/usr/bin/env bash
# Builds the file-loader fuzz target (fuzz_scenario_loader.cpp: the scenario YAML and the URDF
# loaders of host_sim) with clang's libFuzzer + ASan + UBSan from host_sim's own sources (the main
# build is g++), links the system's yaml-cpp, urdfdom and console_bridge, and runs it for a fixed
# number of executions from the shipped scenarios and robots. ctest: exit 0 pass, 77 skip (clang,
# its libFuzzer runtime or a library's headers are not installed; the reason is printed),
# anything else fail. Under CI=true a missing one fails (exit 1).
# Usage: run_fuzz_loaders.sh <source-root> <work-dir> [runs=10000] [max_total_time_s=600]
# Env: FJ_FUZZ_CXX (default clang++), FJ_FUZZ_SEED (default 1: reproducible runs).
set -euo pipefail

src=${1:?source root}
work=${2:?work dir}
runs=${3:-10000}
max_time=${4:-600}
cxx=${FJ_FUZZ_CXX:-clang++}
seed=${FJ_FUZZ_SEED:-1}

. "$(dirname "$0")/fuzz_common.sh"

mkdir -p "$work/obj"
fuzz_probe "with yaml-cpp, urdfdom, console_bridge and inih (libclang-rt-14-dev, libyaml-cpp-dev, liburdfdom-dev, nlohmann-json3-dev, libinih-dev)" \
  "yaml-cpp/yaml.h urdf_parser/urdf_parser.h console_bridge/console.h nlohmann/json.hpp ini.h" \
  "-lyaml-cpp -lurdfdom_model -lconsole_bridge -linih"

flags=(-std=c++20 -g -O1 -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
       -I"$src/host_sim/include" -I"$src/host_sim/src" -I"$src/hal/include" -I"$src/hal/backends/odrive/include"
       -I"$src/hal/backends/cia402/include" -I"$src/firmware/include" -isystem /usr/include/eigen3
       -DFJ_SCENARIO_DIR=\""$src/host_sim/scenarios"\" -DFJ_ROBOT_DIR=\""$src/host_sim/robots"\"
       -DFJ_DRIVES_DIR=\""$src/host_sim/drives"\"
       -DFJ_FUZZ_SCENARIO_DIR=\""$src/host_sim/scenarios"\")
echo "fuzz-loaders: compiling with $("$cxx" --version | head -1)"
# host_sim's sources as they are (the main build checks their warnings with g++); the target
# under clang's strict warnings.
pids=()
# (A scenario's hardware.cia402_boot_bus reads a CANopen bus file and EDS files: canopen/.)
for f in scenario scenario_model robots/urdf_chain canopen/bus_config canopen/eds; do
  "$cxx" "${flags[@]}" -c "$src/host_sim/src/$f.cpp" -o "$work/obj/$(basename "$f").o" &
  pids+=($!)
done
"$cxx" "${flags[@]}" -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Werror \
  -c "$src/tests/protocol/fuzz_scenario_loader.cpp" -o "$work/obj/fuzz_scenario_loader.o"
for p in "${pids[@]}"; do wait "$p"; done
"$cxx" -fsanitize=fuzzer,address,undefined "$work"/obj/*.o -lyaml-cpp -lurdfdom_model -lconsole_bridge -linih \
  -o "$work/fuzz_scenario_loader"

# Seeds: every shipped scenario (byte 0 = 0) and robot (byte 0 = 1), afresh every run.
corpus=$work/corpus
rm -rf "$corpus"
mkdir -p "$corpus"
for f in "$src"/host_sim/scenarios/*.yaml; do { printf '\x00'; cat "$f"; } > "$corpus/$(basename "$f")"; done
for f in "$src"/host_sim/robots/*.urdf; do { printf '\x01'; cat "$f"; } > "$corpus/$(basename "$f")"; done

echo "fuzz-loaders: running (runs=$runs, max_total_time=${max_time}s, seed=$seed)"
# Leaks inside urdfdom (the system's library, not ours) are not counted against the loaders.
echo 'leak:liburdfdom_model' > "$work/lsan.supp"
export LSAN_OPTIONS="suppressions=$work/lsan.supp"
export TMPDIR=$work
fuzz_run fuzz-loaders "$work/fuzz_scenario_loader" 12000 "$corpus" "^note:|" "every bad file was an error message"
