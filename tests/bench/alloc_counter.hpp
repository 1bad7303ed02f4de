#pragma once
// Heap allocations per call as a Google Benchmark user counter. Method: the operator-new trap of
// tests/support (fj::test::NoHeapScope) is armed around the whole timed loop; the count is
// divided by the iteration count (kAvgIterations), so 0 means no call allocated at all.
#include <benchmark/benchmark.h>

#include <cstddef>

#include "alloc_trap.hpp"

namespace fj::bench {

inline void report_allocations(benchmark::State& state, const char* name, std::size_t allocations) {
  state.counters[name] =
      benchmark::Counter(static_cast<double>(allocations), benchmark::Counter::kAvgIterations);
}

}  // namespace fj::bench
