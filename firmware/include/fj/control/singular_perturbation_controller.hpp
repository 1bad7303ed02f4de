#pragma once
// Spong's composite (singular-perturbation) control (docs/derivation_baselines.md, section 4):
//   slow: tau_s = (M(q_l) + J)(q_ld'' - Kd e' - Kp e) + C(q_l, q_l') q_l' + G(q_l),  e = q_l - q_ld
//         (computed torque on the rigid model with the total inertia: the K -> infinity limit)
//   fast: tau_f = -K_f (q_m' - q_l')   (damping of the joint-deflection rate)
//   tau  = tau_s + tau_f
// It needs link positions and velocities and motor velocities. Valid when the joints are stiff
// compared with the slow loop: the fast (deflection) mode, about sqrt(K (J^-1 + M^-1)), must be
// well above the slow bandwidth, and the tracking error is O(eps), K = Kbar / eps^2 (Tikhonov),
// not zero. The fast damping ratio is about K_f / (2 J w_f). K_f = 0 is allowed
// (it is then the rigid law with M + J), which is how the fast term's effect is measured.
#include "fj/config_status.hpp"
#include "fj/control/model_based_law.hpp"
#include "fj/control/k_state.hpp"
#include "fj/control/measurement.hpp"
#include "fj/math/checks.hpp"
#include "fj/model/flexible_joint_model.hpp"
#include "fj/trajectory/desired_trajectory.hpp"

namespace fj {

template <class T, int N>
struct SingularPerturbationGains {
  SquareMat<T, N> Kp = T(100) * SquareMat<T, N>::Identity();  // slow loop [1/s^2], SPD
  SquareMat<T, N> Kd = T(20) * SquareMat<T, N>::Identity();   // slow loop [1/s], SPD
  // Fast damping per joint [N m s/rad], >= 0. Default: about 0.7 of critical damping of the
  // deflection mode of the Section 5 arm's joint 1 (2 * 0.7 * 35 rad/s * J1 = 0.1 kg m^2).
  Vec<T, N> K_f_Nms_per_rad = Vec<T, N>::Constant(T(5));

  ConfigStatus validate() const {
    return first_error({check_spd(Kp, "gains.Kp"), check_spd(Kd, "gains.Kd"),
                        check_finite(K_f_Nms_per_rad, "gains.K_f_Nms_per_rad"),
                        K_f_Nms_per_rad.minCoeff() >= T(0)
                            ? ConfigStatus{}
                            : ConfigStatus{ConfigError::kOutOfRange, "gains.K_f_Nms_per_rad"}});
  }
};

template <class T, int N>
struct SingularPerturbationEvaluation {
  TrajectorySample<T, N> desired{};
  Vec<T, N> e_l = Vec<T, N>::Zero();
  Vec<T, N> de_l = Vec<T, N>::Zero();
  Vec<T, N> tau_slow_Nm = Vec<T, N>::Zero();
  Vec<T, N> tau_fast_Nm = Vec<T, N>::Zero();
  Vec<T, N> tau_Nm = Vec<T, N>::Zero();
};

template <FlexibleJointModel Model>
class SingularPerturbationController
    : public ModelBasedLaw<SingularPerturbationController<Model>, Model,
                           SingularPerturbationGains<typename Model::Scalar, Model::kDof>,
                           SingularPerturbationEvaluation<typename Model::Scalar, Model::kDof>> {
  using Base = ModelBasedLaw<SingularPerturbationController<Model>, Model,
                             SingularPerturbationGains<typename Model::Scalar, Model::kDof>,
                             SingularPerturbationEvaluation<typename Model::Scalar, Model::kDof>>;

 public:
  using typename Base::Evaluation;
  using typename Base::Gains;
  using typename Base::Measurement;
  using typename Base::T;
  using Base::N;

  SingularPerturbationController(const Model& model, const DesiredTrajectory<T, N>& trajectory,
                                 const Gains& gains, T period_s)
      : Base(model, trajectory, gains, period_s) {}

  Evaluation evaluate(const Measurement& y, const RunTime<T>& t) const {
    Evaluation e;
    e.desired = trajectory_.sample(t);
    e.e_l = y.ql_rad - e.desired.q_rad;
    e.de_l = y.dql_rad_s - e.desired.dq_rad_s;
    const Vec<T, N> v = e.desired.ddq_rad_s2 - gains_.Kd * e.de_l - gains_.Kp * e.e_l;
    SquareMat<T, N> total_inertia = model_.inertia(y.ql_rad);
    total_inertia.diagonal() += model_.motor_inertia_kgm2;
    e.tau_slow_Nm = total_inertia * v + bias_force(model_, y.ql_rad, y.dql_rad_s);
    e.tau_fast_Nm = -gains_.K_f_Nms_per_rad.cwiseProduct(y.dqm_rad_s - y.dql_rad_s);
    e.tau_Nm = e.tau_slow_Nm + e.tau_fast_Nm;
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
