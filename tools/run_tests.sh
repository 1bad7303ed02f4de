#!/usr/bin/env bash
# `make test`: configure, build and test every preset of PRESETS and TARGET_PRESETS, with
# ctest -j JOBS, keeping both cores busy to the end:
#   1. the first host preset (host-release) is built;
#   2. then, at the same time, in the background: its ctest (its longest part, the `hil` tier,
#      is lockstep runs in an emulated guest that keep about one core busy) and each target
#      preset's configure, build and ctest (their pil tests run host-release's fj-sim, built in
#      step 1); in the foreground: the other host presets, built and tested in order.
# A long single translation unit at the end of one build leaves a core idle that the others
# then fill. No test's verdict depends on the machine's load (the hil tier is lockstep, the pil
# tier counts instructions under QEMU -icount). Each background job's output is shown, in one
# piece, at the end. Each preset's build and test time goes to build/test-times.txt. Exit
# status: non-zero if any build or test failed.
#   tools/run_tests.sh "PRESETS" "TARGET_PRESETS" JOBS
set -uo pipefail
presets=($1); target_presets=($2); jobs=${3:-2}
cd "$(dirname "$0")/.."
mkdir -p build
times=build/test-times.txt
: > "$times"
status=0
bg_pids=()
bg_logs=()
t_start=$(date +%s)

note() { echo "$*" | tee -a "$times"; }

# build PRESET: configure and build; prints the seconds taken, or returns 1.
build() {
  local t0; t0=$(date +%s)
  cmake --preset "$1" && cmake --build --preset "$1" -j "$jobs" || return 1
  echo "$(( $(date +%s) - t0 ))" > "build/.build-seconds-$1"
}

# background NAME COMMAND...: runs COMMAND with its output in build/test-<NAME>.log.
background() {
  local name=$1; shift
  local log=build/test-$name.log
  ( "$@" ) > "$log" 2>&1 &
  bg_pids+=($!)
  bg_logs+=("$log")
}

# The whole of one target preset, in the background: configure, build, ctest.
target_preset() {
  local p=$1 t1 t2
  if ! build "$p"; then echo "preset $p: BUILD FAILED" >> "$times"; return 1; fi
  t1=$(date +%s)
  ctest --preset "$p" -j "$jobs" --output-on-failure; local rc=$?
  t2=$(date +%s)
  echo "preset $p: configure+build $(cat "build/.build-seconds-$p") s, ctest $((t2 - t1)) s (in the background, beside the host presets), exit $rc" >> "$times"
  return $rc
}

start_targets() {
  for tp in "${target_presets[@]}"; do
    echo "== preset $tp (in the background: build/test-$tp.log)"
    background "$tp" target_preset "$tp"
  done
  target_presets=()
}

first=1
for p in "${presets[@]}"; do
  echo "== preset $p"
  if ! build "$p"; then
    note "preset $p: BUILD FAILED"
    status=1
    [ $first = 1 ] && start_targets
    first=0
    continue
  fi
  if [ $first = 1 ]; then
    first=0
    note "preset $p: configure+build $(cat "build/.build-seconds-$p") s, ctest in the background"
    background "$p" bash -c "t=\$(date +%s); ctest --preset $p -j $jobs --output-on-failure; rc=\$?;
      echo \"preset $p: ctest \$(( \$(date +%s) - t )) s (in the background), exit \$rc\" >> $times; exit \$rc"
    start_targets
    continue
  fi
  t1=$(date +%s)
  ctest --preset "$p" -j "$jobs" --output-on-failure || status=1
  note "preset $p: configure+build $(cat "build/.build-seconds-$p") s, ctest $(( $(date +%s) - t1 )) s"
done
start_targets  # when PRESETS is empty

for i in "${!bg_pids[@]}"; do
  wait "${bg_pids[$i]}"; rc=$?
  echo "== background job: ${bg_logs[$i]} (exit $rc)"
  cat "${bg_logs[$i]}"
  [ "$rc" = 0 ] || status=1
done
note "make test: $(( $(date +%s) - t_start )) s in all, exit $status"
echo "== times"; cat "$times"
exit $status
