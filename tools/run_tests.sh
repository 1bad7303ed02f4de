#!/usr/bin/env bash
# `make test`: configure, build and test every preset of PRESETS and TARGET_PRESETS, in order,
# with ctest -j JOBS. Each host preset's ctest runs in the background from the moment that
# preset is built, while the next presets build: host-release's longest part, the `hil` tier, is
# lockstep runs in an emulated guest that keep about one core busy; host-asan's runs beside the
# cortex builds. Their output is shown, in one piece, at the end. (Running the cortex builds
# beside the host-asan build as well made make test slower: 1045 s against 864 s, hil_runs
# 637 s against 304 s, README.) Each preset's build and test time, test count, failures and
# skips go to build/test-times.txt.
# No silent skips: every ctest run writes a JUnit report, and tests/support/skip_report.py
# counts as a skip each test ctest did not run for a reason of its own (SKIP_RETURN_CODE, a
# SKIP_REGULAR_EXPRESSION, DISABLED) and each GoogleTest case that printed "[  SKIPPED ]" inside
# a passing test. A skip fails the preset unless tests/skip_allowlist.txt names it with a
# reason; under CI=true (CI sets it; toolchain/setup.sh has installed everything) every skip
# fails it.
# Exit status: non-zero if any build or test failed or a test skipped without leave.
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

# New build trees use Ninja (toolchain/setup.sh installs ninja-build): it compiles a target's
# sources as soon as their inputs exist, where Make's generator first waits for every library
# the target links. An existing tree keeps the generator it was made with.
command -v ninja > /dev/null && export CMAKE_GENERATOR=${CMAKE_GENERATOR:-Ninja}
python=/usr/bin/python3
gate_args=(--allowlist tests/skip_allowlist.txt)
[ "${CI:-}" = true ] && gate_args+=(--ci)
# Output kept in the JUnit report for a passing test (ctest's default, 1 KiB, would cut off the
# "[  SKIPPED ]" lines of a long gtest run).
out_max=$((64 * 1024 * 1024))

# ctest_preset PRESET NOTE: PRESET's ctest, then its skips judged against the allow-list. Its
# last line of output is the preset's summary for build/test-times.txt ("preset P: ctest S s
# NOTE, T tests, F failed, K skipped (A allowed)"). Exit status 0 only when ctest passed and
# every skip is allowed.
ctest_preset() {
  local p=$1 note=$2 t rc junit
  t=$(date +%s)
  junit=$PWD/build/ctest-junit-$p.xml
  rm -f "$junit"
  ctest --preset "$p" -j "$jobs" --output-on-failure --output-junit "$junit" \
        --test-output-size-passed "$out_max" --test-output-size-failed "$out_max"
  rc=$?
  "$python" tests/support/skip_report.py --junit "$junit" "${gate_args[@]}" --ctest-exit "$rc" \
    --summary "preset $p: ctest $(( $(date +%s) - t )) s$note"
}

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
    ctest_preset "$p" " (in the background)" > "$bg_log" 2>&1 &
    bg_pids+=($!)
    bg_presets+=("$p")
    note "preset $p: configure+build $((t1 - t0)) s, ctest in the background"
    continue
  fi
  note "preset $p: configure+build $((t1 - t0)) s"
  fg_log=build/test-$p.log
  ctest_preset "$p" "" 2>&1 | tee "$fg_log" || status=1
  tail -n 1 "$fg_log" >> "$times"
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
