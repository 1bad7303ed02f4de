#pragma once
// fj::sim::simulate for the hand-written arms, one translation unit each (runner_two_link.cpp,
// runner_one_link.cpp): each instantiates every law on both paths, and as one unit (runner.cpp)
// they were the longest compile of the fj_sim library, which every tool and test waits for.
#include "fj/sim/runner.hpp"

namespace fj::sim::detail {

RunResult simulate_two_link(const Scenario& sc, const ProgressFn& progress);
RunResult simulate_two_link_float(const Scenario& sc, const ProgressFn& progress);
RunResult simulate_one_link(const Scenario& sc, const ProgressFn& progress);

}  // namespace fj::sim::detail
