#!/usr/bin/env bash
# `make test`: configure, build and test every preset of PRESETS and TARGET_PRESETS, in order,
# with ctest -j JOBS. Each host preset's ctest runs in the background from the moment that
# preset is built, while the next presets build: host-release's longest part, the `hil` tier, is
# lockstep runs in an emulated guest that keep about one core busy; host-asan's runs beside the
# cortex builds. Their output is shown, in one piece, at the end. (Running the cortex builds
# beside the host-asan build as well made make test slower: 1045 s against 864 s, hil_runs
# 637 s against 304 s, README.) Each preset's build and test time goes to build/test-times.txt. Exit status: non-zero
# if any build or test failed.
#   tools/run_tests.sh "PRESETS" "TARGET_PRESETS" JOBS
set -uo pipefail
presets=($1); target_presets=($2); jobs=${3:-2}
cd "$(dirname "$0")/.."
mkdir -p build
times=build/test-times.txt
: > "$times"
status=0
bg_pids=()
bg_presets=()
t_start=$(date +%s)

note() { echo "$*" | tee -a "$times"; }

n_host=${#presets[@]}
i=0
for p in "${presets[@]}" "${target_presets[@]}"; do
  i=$((i + 1))
  echo "== preset $p"
  t0=$(date +%s)
  if ! { cmake --preset "$p" && cmake --build --preset "$p" -j "$jobs"; }; then
    note "preset $p: BUILD FAILED after $(( $(date +%s) - t0 )) s"
    status=1
    continue
  fi
  t1=$(date +%s)
  if [ "$i" -le "$n_host" ]; then
    bg_log=build/test-background-$p.log
    ( t=$(date +%s); ctest --preset "$p" -j "$jobs" --output-on-failure > "$bg_log" 2>&1; rc=$?
      echo "preset $p: ctest $(( $(date +%s) - t )) s (in the background), exit $rc" >> "$bg_log"
      exit $rc ) &
    bg_pids+=($!)
    bg_presets+=("$p")
    note "preset $p: configure+build $((t1 - t0)) s, ctest in the background"
    continue
  fi
  ctest --preset "$p" -j "$jobs" --output-on-failure || status=1
  t2=$(date +%s)
  note "preset $p: configure+build $((t1 - t0)) s, ctest $((t2 - t1)) s"
done

for k in "${!bg_pids[@]}"; do
  wait "${bg_pids[$k]}"; bg_rc=$?
  bg_log=build/test-background-${bg_presets[$k]}.log
  echo "== ctest of preset ${bg_presets[$k]} (ran in the background)"
  cat "$bg_log"
  tail -n 1 "$bg_log" >> "$times"
  [ "$bg_rc" = 0 ] || status=1
done
note "make test: $(( $(date +%s) - t_start )) s in all, exit $status"
echo "== times"; cat "$times"
exit $status
