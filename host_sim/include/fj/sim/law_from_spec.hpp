#pragma once
// The scenario's controller law, built from its `controller` section: the one composition step
// that fj-sim (runner_impl.hpp's simulate_in) and the HIL tools (hil/scenario_controller.hpp:
// fj-controller, fj-replay) share, so a HIL run's controller is fj-sim's, number for number.
// Host-only (throws ScenarioError).
#include <string>
#include <type_traits>

#include "fj/control/adaptive_controller.hpp"
#include "fj/control/feedback_linearization_controller.hpp"
#include "fj/control/nonadaptive_controller.hpp"
#include "fj/control/rigid_computed_torque_controller.hpp"
#include "fj/sim/builders.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/trajectory/desired_trajectory.hpp"

namespace fj::sim {

// A model in the controller's scalar S (the truth's own for double).
template <class S, class Model>
struct InScalar {
  using type = Model;
  static const Model& of(const Model& m) { return m; }
};
template <template <class> class ModelT>
struct InScalar<float, ModelT<double>> {
  using type = ModelT<float>;
  static ModelT<float> of(const ModelT<double>& m) { return cast_model<ModelT, float>(m); }
};

// Builds sc.controller.type's law in the scalar S on `truth` (the plant's model; the law's own
// model is build_controller_model's, with controller.model_scale) tracking `traj`, checks its
// configuration, and returns go(controller). The paper's two laws run in double only. Throws
// ScenarioError for an unknown law, a float paper law, or a configuration the law rejects.
template <class S, class Model, class F>
decltype(auto) with_law(const Scenario& sc, const Model& truth,
                        const DesiredTrajectory<S, Model::kDof>& traj, F&& go) {
  constexpr int N = Model::kDof;
  constexpr int P = Model::kParams;
  using CModel = typename InScalar<S, Model>::type;
  constexpr bool kDouble = std::is_same_v<S, double>;
  auto checked = [&](auto& c) -> decltype(auto) {
    // controller.friction_compensation (the laws derived from ModelBasedLaw; the parser refuses
    // it for the paper's two).
    if constexpr (requires { c.set_friction_compensation(build_friction_compensation<S, N>(sc.controller)); })
      if (sc.controller.friction_compensation.enabled)
        c.set_friction_compensation(build_friction_compensation<S, N>(sc.controller));
    if (!c.config_status().ok())
      throw ScenarioError(sc.name + ": " + c.config_status().field + ": " + describe(c.config_status().error));
    return go(c);
  };
  const std::string& type = sc.controller.type;
  const S period = static_cast<S>(sc.period_s);
  if (type == "joint_impedance")  // runner_impl.hpp's simulate_in builds it where it runs
    throw ScenarioError(sc.name + ": controller.type: joint_impedance runs in fj-sim only, on the direct path "
                        "(path: direct), in double, on the two-link arm and the serial chains");
  if constexpr (kDouble) {
    if (type == "adaptive") {
      AdaptiveController<Model> c(truth, traj, build_tracking_gains<double, N>(sc.controller),
                                  build_adaptation_gains<double, N, P>(sc.controller),
                                  build_initial_estimates<double, N, P>(sc.controller, truth), sc.period_s);
      return checked(c);
    }
    if (type == "nonadaptive") {
      const Model model = build_controller_model(truth, sc.controller);
      NonadaptiveController<Model> c(model, traj, build_tracking_gains<double, N>(sc.controller), sc.period_s);
      return checked(c);
    }
  } else {
    if (type == "adaptive" || type == "nonadaptive")
      throw ScenarioError(sc.name + ": --scalar float: the paper's laws run in double only in fj-sim (the PIL images run them in float)");
  }
  const Model model_d = build_controller_model(truth, sc.controller);  // controller.model_scale
  const CModel model = InScalar<S, Model>::of(model_d);
  if (type == "rigid_ct") {
    RigidComputedTorqueController<CModel> c(model, traj, build_computed_torque_gains<S, N>(sc.controller), period);
    return checked(c);
  }
  if (type == "motor_pd") {
    MotorPdGravityController<CModel> c(model, traj, build_motor_pd_gains<S, N>(sc.controller), period);
    return checked(c);
  }
  if (type == "singular_perturbation") {
    SingularPerturbationController<CModel> c(
        model, traj, build_singular_perturbation_gains<S, N>(sc.controller), period);
    return checked(c);
  }
  if (type == "passivity_based") {
    PassivityBasedController<CModel> c(model, traj, build_passivity_based_gains<S, N>(sc.controller), period);
    return checked(c);
  }
  if (type == "adaptive_passivity") {
    AdaptivePassivityController<CModel> c(model, traj, build_adaptive_passivity_gains<S>(sc.controller, model_d),
                                          period);
    return checked(c);
  }
  if (type == "torque_feedback") {
    TorqueFeedbackController<CModel> c(model, traj, build_torque_feedback_gains<S, N>(sc.controller), period);
    return checked(c);
  }
  if (type == "feedback_linearization") {
    FeedbackLinearizationController<CModel> c(
        model, traj, build_feedback_linearization_gains<S, N>(sc.controller), period);
    return checked(c);
  }
  throw ScenarioError(sc.name + ": controller.type: unknown law '" + type + "'");
}

}  // namespace fj::sim
