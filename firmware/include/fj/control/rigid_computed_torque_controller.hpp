#pragma once
// Rigid-model computed torque that ignores the elasticity (the baseline that shows why the
// elasticity matters; docs/derivation_baselines.md, section 2):
//   e   = q_l - q_ld
//   tau = M(q_l) (q_ld'' - Kd e' - Kp e) + C(q_l, q_l') q_l' + G(q_l)
// computed from link measurements only and applied at the motors as if they were the links. It
// treats the arm as rigid with no rotor inertia: the spring and J are both ignored. (The rigid
// law with the total inertia M + J is the slow part of SingularPerturbationController.)
#include "fj/config_status.hpp"
#include "fj/control/model_based_law.hpp"
#include "fj/control/computed_torque_gains.hpp"
#include "fj/control/k_state.hpp"
#include "fj/control/measurement.hpp"
#include "fj/math/checks.hpp"
#include "fj/model/flexible_joint_model.hpp"
#include "fj/trajectory/desired_trajectory.hpp"

namespace fj {

template <class T, int N>
struct RigidComputedTorqueEvaluation {
  TrajectorySample<T, N> desired{};
  Vec<T, N> e_l = Vec<T, N>::Zero();
  Vec<T, N> de_l = Vec<T, N>::Zero();
  Vec<T, N> v = Vec<T, N>::Zero();  // commanded link acceleration [rad/s^2]
  Vec<T, N> tau_Nm = Vec<T, N>::Zero();
};

template <FlexibleJointModel Model>
class RigidComputedTorqueController
    : public ModelBasedLaw<RigidComputedTorqueController<Model>, Model,
                           ComputedTorqueGains<typename Model::Scalar, Model::kDof>,
                           RigidComputedTorqueEvaluation<typename Model::Scalar, Model::kDof>> {
  using Base = ModelBasedLaw<RigidComputedTorqueController<Model>, Model,
                             ComputedTorqueGains<typename Model::Scalar, Model::kDof>,
                             RigidComputedTorqueEvaluation<typename Model::Scalar, Model::kDof>>;

 public:
  using typename Base::Evaluation;
  using typename Base::Gains;
  using typename Base::Measurement;
  using typename Base::T;
  using Base::N;

  RigidComputedTorqueController(const Model& model, const DesiredTrajectory<T, N>& trajectory,
                                const Gains& gains, T period_s)
      : Base(model, trajectory, gains, period_s) {}

  Evaluation evaluate(const Measurement& y, const RunTime<T>& t) const {
    Evaluation e;
    e.desired = trajectory_.sample(t);
    e.e_l = y.ql_rad - e.desired.q_rad;
    e.de_l = y.dql_rad_s - e.desired.dq_rad_s;
    e.v = e.desired.ddq_rad_s2 - gains_.Kd * e.de_l - gains_.Kp * e.e_l;
    e.tau_Nm = model_.inertia(y.ql_rad) * e.v + bias_force(model_, y.ql_rad, y.dql_rad_s);
    // Motor friction feed-forward (set_friction_compensation) at the nominal motor velocity: this
    // law has no motor reference velocity, so the desired link velocity's (q_m ~ q_l).
    e.tau_Nm += this->friction_feedforward_Nm(e.desired.dq_rad_s);
    return e;
  }

 private:
  using Base::gains_;
  using Base::model_;
  using Base::trajectory_;
};

}  // namespace fj
