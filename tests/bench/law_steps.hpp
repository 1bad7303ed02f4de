#pragma once
// The timed loop of the law benchmarks (controller_bench.cpp, chain_bench.cpp): one step() per
// iteration at t = (i mod 1000) * period on a fixed measurement (not fed back: no plant in the
// loop, so the law's arithmetic is what is timed). Counters: heap allocations per call (must
// be 0) and the fraction of steps that returned a fault (a faulted step skips the law; expected
// 0, reported so that a cheap fault path cannot pass for a fast law).
#include <benchmark/benchmark.h>

#include <cstddef>

#include "alloc_counter.hpp"
#include "fj/control/measurement.hpp"

namespace fj::bench {

template <class Controller>
void time_law_steps(benchmark::State& state, Controller& c,
                    const JointMeasurement<typename Controller::T, Controller::N>& y, double period_s) {
  using T = typename Controller::T;
  std::size_t i = 0;
  std::size_t faults = 0;
  fj::test::NoHeapScope heap;
  for (auto _ : state) {
    const auto cmd = c.step(y, static_cast<T>(static_cast<double>(i % 1000) * period_s));
    benchmark::DoNotOptimize(cmd);
    faults += cmd.fault == StepFault::kNone ? 0u : 1u;
    ++i;
  }
  report_allocations(state, "allocs_per_call", heap.allocations());
  state.counters["fault_fraction"] =
      benchmark::Counter(static_cast<double>(faults), benchmark::Counter::kAvgIterations);
}

}  // namespace fj::bench
