#pragma once
// fj::sim::simulate for `model.type: serial_chain`: the URDF's joint count picks the
// instantiation, one translation unit per joint count (runner_chain_N.cpp, generated from
// runner_chain.cpp.in), dispatched by the generated runner_chain_dispatch.cpp.
#include "fj/sim/runner.hpp"

namespace fj::sim::detail {

RunResult simulate_chain(const Scenario& sc, const ProgressFn& progress);

}  // namespace fj::sim::detail
