// The closed-loop run on the paper's two-link arm (runner_models.hpp).
#include "runner_impl.hpp"
#include "runner_models.hpp"

namespace fj::sim::detail {

RunResult simulate_two_link(const Scenario& sc, const ProgressFn& progress) {
  if (sc.scalar == "float") {
#ifdef FJ_SIM_WITHOUT_ONE_LINK_AND_FLOAT
    throw ScenarioError(sc.name + ": scalar: float is not built in (FJ_SIM_ONE_LINK_AND_FLOAT=OFF, as in the "
                        "host-asan preset)");
#else
    return simulate_two_link_float(sc, progress);
#endif
  }
  return simulate_with(sc, build_model<TwoLinkPlanarArm<double>>(sc.model), progress);
}

}  // namespace fj::sim::detail
