#pragma once
// The step contract shared by the baseline controllers (rigid computed torque, motor PD with
// gravity compensation, singular perturbation, feedback linearisation), the same one the paper's
// laws keep:
//   - an invalid configuration commands zero torque with StepFault::kInvalidConfig;
//   - a non-finite measurement or time commands zero torque with kNonFiniteMeasurement;
//   - a non-finite law output commands zero torque with kNonFiniteCommand;
//   and in the two last cases the controller's stored evaluation is left untouched.
// Also the model checks every model-based law makes once, at construction.
#include <cmath>

#include "fj/config_status.hpp"
#include "fj/control/measurement.hpp"
#include "fj/math/checks.hpp"
#include "fj/model/flexible_joint_model.hpp"
#include "fj/trajectory/run_time.hpp"

namespace fj {

template <FlexibleJointModel Model>
ConfigStatus check_model(const Model& model) {
  return first_error(
      {check_finite(model.theta, "model.theta"),
       check_all_positive(model.motor_inertia_kgm2, "model.motor_inertia_kgm2"),
       check_all_positive(model.stiffness_Nm_per_rad, "model.stiffness_Nm_per_rad")});
}

// `evaluate(y, t)` returns an evaluation with a `tau_Nm` member; on success it is stored in
// `last` and its torque commanded.
template <class T, int N, class Evaluate, class Evaluation>
TorqueCommand<T, N> checked_step(const ConfigStatus& config, const JointMeasurement<T, N>& y, const RunTime<T>& t,
                                 const Evaluate& evaluate, Evaluation& last) {
  TorqueCommand<T, N> cmd;
  if (!config.ok()) {
    cmd.fault = StepFault::kInvalidConfig;
    return cmd;
  }
  if (!y.finite() || !t.finite()) {
    cmd.fault = StepFault::kNonFiniteMeasurement;
    return cmd;
  }
  const Evaluation e = evaluate(y, t);
  if (!all_finite(e.tau_Nm)) {
    cmd.fault = StepFault::kNonFiniteCommand;
    return cmd;
  }
  last = e;
  cmd.tau_Nm = e.tau_Nm;
  return cmd;
}

}  // namespace fj
