#pragma once
// SysTick counts spent in the loop tick, accumulated over a run. Under QEMU `-icount shift=N`
// the virtual clock advances 2^N ns per instruction and SysTick counts at 25 MHz (40 ns), so
// instructions = counts * 40 / 2^N (tests/pil/run_pil.py converts; docs/benchmarks.md).
#include <cstdint>

namespace fj::pil {

struct TickCost {
  std::uint64_t sum_counts = 0;
  std::uint32_t max_counts = 0;
  std::uint32_t min_counts = UINT32_MAX;
  std::uint32_t samples = 0;
  std::uint32_t overruns = 0;  // ticks that ended with the next SysTick already pending
  std::uint32_t max_sample = 0;             // index (from 0) of the first tick at max_counts
  std::uint32_t max_counts_after_first = 0;  // the worst tick but the first (Run's start)

  // `start` and `end` are SysTick values read at the tick's start and end. The counter runs
  // down from period_counts - 1 and reloads; at the tick's entry it may still read 0 (the
  // reload value is loaded on the next clock), hence the modular difference. Valid for ticks
  // shorter than one period; longer ones are counted by `overrun`.
  void add(std::uint32_t start, std::uint32_t end, std::uint32_t period_counts, bool overrun) {
    const std::uint32_t elapsed = (start + period_counts - end) % period_counts;
    if (overrun) ++overruns;
    sum_counts += elapsed;
    if (elapsed > max_counts) max_counts = elapsed, max_sample = samples;
    if (samples > 0 && elapsed > max_counts_after_first) max_counts_after_first = elapsed;
    if (elapsed < min_counts) min_counts = elapsed;
    ++samples;
  }
};

}  // namespace fj::pil
