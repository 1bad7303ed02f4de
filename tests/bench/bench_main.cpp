// fj_bench: Google Benchmark's own main. The benchmarks live in *_bench.cpp, one file per
// subject (controller steps, plant, firmware tick).
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
