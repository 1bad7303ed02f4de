#pragma once
// Exact feedback linearisation of the flexible-joint model (De Luca; Spong), from positions and
// velocities only (docs/derivation_baselines.md, section 5). The link position is a flat output
// of relative degree 4: with q_l'', q_l''' and h computed from the model
// (fj/control/link_motion.hpp),
//   M q_l'''' = K (q_m'' - q_l'') - h,   J q_m'' = tau - K (q_m - q_l).
// Imposing q_l'''' = v,
//   e = q_l - q_ld,  v = q_ld'''' - k3 (q_l''' - q_ld''') - k2 (q_l'' - q_ld'') - k1 e' - k0 e
//   tau = J (q_l'' + K^-1 (M v + h)) + K (q_m - q_l)
// gives per joint e'''' + k3 e''' + k2 e'' + k1 e' + k0 e = 0 with exact parameters.
// Link acceleration and jerk are never measured. Needs q_l, q_l', q_m, q_m' and a C^4 trajectory.
#include "fj/config_status.hpp"
#include "fj/control/model_based_law.hpp"
#include "fj/control/feedback_linearization_gains.hpp"
#include "fj/control/k_state.hpp"
#include "fj/control/link_motion.hpp"
#include "fj/control/measurement.hpp"
#include "fj/math/checks.hpp"
#include "fj/model/flexible_joint_model.hpp"
#include "fj/trajectory/desired_trajectory.hpp"

namespace fj {

template <class T, int N>
struct FeedbackLinearizationEvaluation {
  TrajectorySample<T, N> desired{};
  LinkMotion<T, N> link{};            // computed q_l'', q_l''', h
  Vec<T, N> e_l = Vec<T, N>::Zero();  // e and its derivatives 1..3 (2, 3 from the model)
  Vec<T, N> de_l = Vec<T, N>::Zero();
  Vec<T, N> dde_l = Vec<T, N>::Zero();
  Vec<T, N> d3e_l = Vec<T, N>::Zero();
  Vec<T, N> v = Vec<T, N>::Zero();  // commanded q_l'''' [rad/s^4]
  Vec<T, N> tau_Nm = Vec<T, N>::Zero();
};

template <FlexibleJointModel Model>
class FeedbackLinearizationController
    : public ModelBasedLaw<FeedbackLinearizationController<Model>, Model,
                           FeedbackLinearizationGains<typename Model::Scalar, Model::kDof>,
                           FeedbackLinearizationEvaluation<typename Model::Scalar, Model::kDof>> {
  using Base = ModelBasedLaw<FeedbackLinearizationController<Model>, Model,
                             FeedbackLinearizationGains<typename Model::Scalar, Model::kDof>,
                             FeedbackLinearizationEvaluation<typename Model::Scalar, Model::kDof>>;

 public:
  using typename Base::Evaluation;
  using typename Base::Gains;
  using typename Base::Measurement;
  using typename Base::T;
  using Base::N;

  FeedbackLinearizationController(const Model& model, const DesiredTrajectory<T, N>& trajectory,
                                  const Gains& gains, T period_s)
      : Base(model, trajectory, gains, period_s) {}

  Evaluation evaluate(const Measurement& y, const RunTime<T>& t) const {
    Evaluation e;
    e.desired = trajectory_.sample(t);
    const auto& d = e.desired;
    e.link = link_motion(model_, y);
    e.e_l = y.ql_rad - d.q_rad;
    e.de_l = y.dql_rad_s - d.dq_rad_s;
    e.dde_l = e.link.ddq_rad_s2 - d.ddq_rad_s2;
    e.d3e_l = e.link.d3q_rad_s3 - d.d3q_rad_s3;
    e.v = d.d4q_rad_s4 - gains_.k3_per_s.cwiseProduct(e.d3e_l) -
          gains_.k2_per_s2.cwiseProduct(e.dde_l) - gains_.k1_per_s3.cwiseProduct(e.de_l) -
          gains_.k0_per_s4.cwiseProduct(e.e_l);
    const Vec<T, N>& K = model_.stiffness_Nm_per_rad;
    const Vec<T, N> qm_dd =
        e.link.ddq_rad_s2 + (e.link.inertia * e.v + e.link.h_Nm_per_s2).cwiseQuotient(K);
    e.tau_Nm = model_.motor_inertia_kgm2.cwiseProduct(qm_dd) + K.cwiseProduct(y.qm_rad - y.ql_rad);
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
