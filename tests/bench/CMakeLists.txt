# Micro-benchmarks: Google Benchmark, normal release flags. Not part of the
# timed test run: `make bench` runs fj_bench directly. With -DFJ_BENCH_CTEST=ON a smoke entry
# labelled only `bench` is registered (ctest -L bench); by default no ctest entry exists, so a
# plain `ctest` never times anything.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "tests/bench: Google Benchmark not found (Debian libbenchmark-dev); fj_bench skipped")
  return()
endif()

# EXCLUDE_FROM_ALL: `make bench` builds it by name; the presets' builds for `make test` skip its
# ~2 min of compile, as no test runs it.
add_executable(fj_bench EXCLUDE_FROM_ALL
  bench_main.cpp
  controller_bench.cpp
  plant_bench.cpp
  firmware_tick_bench.cpp
  chain_bench.cpp
  codegen_bench.cpp)
target_link_libraries(fj_bench PRIVATE fj_core fj_sim fj_test_support benchmark::benchmark fj_warnings)
target_compile_definitions(fj_bench PRIVATE FJ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/host_sim/scenarios")

option(FJ_BENCH_CTEST "Register fj_bench as a ctest test (label bench only)" OFF)
if(FJ_BENCH_CTEST)
  add_test(NAME bench.host.fj_bench COMMAND fj_bench --benchmark_min_time=0.05)
  set_tests_properties(bench.host.fj_bench PROPERTIES LABELS bench)
endif()
