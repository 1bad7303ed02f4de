// The closed-loop run on the paper's two-link arm (runner_models.hpp).
#include "runner_impl.hpp"
#include "runner_models.hpp"

namespace fj::sim::detail {

RunResult simulate_two_link(const Scenario& sc, const ProgressFn& progress) {
  if (sc.scalar == "float") return simulate_two_link_float(sc, progress);
  return simulate_with(sc, build_model<TwoLinkPlanarArm<double>>(sc.model), progress);
}

}  // namespace fj::sim::detail
