# Sourced by the fuzz scripts (run_fuzz.sh, run_fuzz_loop.sh, run_fuzz_loaders.sh): what each
# needs alike. Expects `cxx`, `work`, `runs`, `max_time` and `seed` to be set.

# fuzz_missing REASON: a tool or library is not installed. Skip (exit 77, ctest's skip code),
# or under CI=true, where toolchain/setup.sh has installed everything, fail (exit 1).
fuzz_missing() {
  if [ "${CI:-}" = true ]; then echo "FAIL (CI=true: nothing may be missing): $*"; exit 1; fi
  echo "SKIPPED: $*"; exit 77
}

# fuzz_probe WHAT [INCLUDES] [LIBS]: can $cxx link a libFuzzer + ASan + UBSan target (with the
# given headers and libraries)? An empty target, so that a missing runtime skips while a compile
# error in our own target fails.
fuzz_probe() {
  local what=$1 includes=${2:-} libs=${3:-}
  command -v "$cxx" >/dev/null 2>&1 ||
    fuzz_missing "$cxx not found (Debian packages clang and libclang-rt-14-dev, toolchain/setup.sh)"
  mkdir -p "$work"
  local probe="$work/probe.cpp" h
  {
    printf '%s\n' '#include <cstddef>' '#include <cstdint>'
    for h in $includes; do printf '#include <%s>\n' "$h"; done
    printf '%s\n' 'extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }'
  } > "$probe"
  # shellcheck disable=SC2086  # libs is a word list
  if ! "$cxx" -std=c++20 -fsanitize=fuzzer,address,undefined "$probe" $libs -o "$work/probe" 2> "$work/probe.log"; then
    sed 's/^/  /' "$work/probe.log" | head -5
    fuzz_missing "$cxx cannot link -fsanitize=fuzzer,address,undefined $what"
  fi
}

# fuzz_run NAME BINARY MAX_LEN CORPUS GREP_EXTRA OK_TEXT: runs BINARY for `runs` executions (at
# most `max_time` s) with the sanitizers halting on the first report, prints the findings and
# the statistics, and exits 1 on any failure. libFuzzer's own crash exit code is 77, ctest's
# skip code here: every failure is mapped to 1.
fuzz_run() {
  local name=$1 bin=$2 max_len=$3 corpus=$4 grep_extra=$5 ok_text=$6
  export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1"
  export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
  local status=0 start elapsed done_runs
  start=$(date +%s)
  # -entropic=0: libFuzzer's plain power schedule. The entropic one (the default) spent 26 % of
  # the whole-loop target's CPU updating feature frequencies (perf); 1e6 executions from the same
  # seed corpus took 99 CPU-s against 112 and reached the same coverage (2314 against 2313 edges).
  "$bin" -runs="$runs" -max_total_time="$max_time" -seed="$seed" -entropic=0 \
    -max_len="$max_len" -print_final_stats=1 -artifact_prefix="$work/" "$corpus" \
    > "$work/fuzz.log" 2>&1 || status=$?
  elapsed=$(( $(date +%s) - start ))
  grep -E "${grep_extra}invariant violated|ERROR:|runtime error" "$work/fuzz.log" | head -8 || true
  tail -8 "$work/fuzz.log"
  done_runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/fuzz.log" | tail -1)
  echo "$name: ${done_runs:-?} executions in ${elapsed} s"
  if [ "$status" -ne 0 ]; then
    echo "FAIL: the fuzz target exited with $status; log and failing input in $work/"
    ls "$work"/crash-* "$work"/leak-* "$work"/timeout-* 2>/dev/null | head -3 || true
    exit 1
  fi
  if [ "${done_runs:-0}" -lt "$runs" ]; then
    echo "NOTE: stopped by max_total_time (${max_time} s) before $runs executions: a slow machine"
  fi
  echo "$name: OK, $ok_text"
}
