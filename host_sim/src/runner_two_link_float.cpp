// The closed-loop run on the paper's two-link arm with the controller and the loop in float, as
// on the Cortex-M4F, the plant in double (fj-sim --scalar float; runner_models.hpp).
#include "runner_impl.hpp"
#include "runner_models.hpp"

namespace fj::sim::detail {

RunResult simulate_two_link_float(const Scenario& sc, const ProgressFn& progress) {
  return simulate_in<float>(sc, build_model<TwoLinkPlanarArm<double>>(sc.model), progress);
}

}  // namespace fj::sim::detail
