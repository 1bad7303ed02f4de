#pragma once
// Passivity-based tracking for elastic joints (Brogliato, Ortega & Lozano, Automatica 31(7),
// 1995: the fixed-parameter form of the Lozano-Brogliato scheme; docs/derivation_passivity.md).
// Measures what the paper's laws measure: q_l, q_l', q_m, q_m'. With Lambda diagonal positive:
//   e_l  = q_l - q_ld,             q_r'  = q_ld' - Lambda e_l,   s_l = q_l' - q_r'
//   r    = M(q_l) q_r'' + C(q_l, q_l') q_r' + G(q_l) - Kv_l s_l
//   q_md = q_ld + K^-1 r                                   (the motor reference)
//   e_m  = q_m - q_md,             q_mr' = q_md' - Lambda e_m,   s_m = q_m' - q_mr'
//   tau  = J q_mr'' + r - Kv_m s_m
// With the model exact the closed loop has
//   V  = s_l'M s_l/2 + s_m'J s_m/2 + (e_m - e_l)'K (e_m - e_l)/2
//   V' = -s_l'Kv_l s_l - s_m'Kv_m s_m - (e_m - e_l)'Lambda K (e_m - e_l)   <= 0,
// so (s_l, s_m, e_m - e_l) -> 0 exponentially and e_l -> 0 (e_l' = -Lambda e_l + s_l): global
// exponential tracking in continuous time. q_md' and q_md'' are r' and r'' along the motion:
// r = Y(q, q', q_r', q_r'') theta - Kv_l s_l on second-order jets, with q'' and q''' of the
// model (fj/control/link_motion.hpp), so the law needs q_ld up to its fourth derivative and no
// finite difference. Stateless: evaluate() at any (measurement, t) is the continuous-time law.
#include "fj/config_status.hpp"
#include "fj/control/model_based_law.hpp"
#include "fj/control/k_state.hpp"
#include "fj/control/link_motion.hpp"
#include "fj/control/measurement.hpp"
#include "fj/math/checks.hpp"
#include "fj/math/jet.hpp"
#include "fj/model/flexible_joint_model.hpp"
#include "fj/trajectory/desired_trajectory.hpp"

namespace fj {

template <class T, int N>
struct PassivityBasedGains {
  // Defaults tuned on the paper's arm at 1 kHz (docs/derivation_passivity.md, "Gains"): the
  // three decay rates Kv_l / M, Kv_m / J and Lambda are all 10-50 rad/s, an order below the
  // 1 kHz hold's phase limit.
  Vec<T, N> Lambda_per_s = Vec<T, N>::Constant(T(20));          // > 0 (diagonal)
  Vec<T, N> Kv_link_Nms_per_rad = Vec<T, N>::Constant(T(10));   // > 0 (diagonal)
  Vec<T, N> Kv_motor_Nms_per_rad = Vec<T, N>::Constant(T(5));   // > 0 (diagonal)

  ConfigStatus validate() const {
    return first_error({check_all_positive(Lambda_per_s, "gains.Lambda_per_s"),
                        check_all_positive(Kv_link_Nms_per_rad, "gains.Kv_link_Nms_per_rad"),
                        check_all_positive(Kv_motor_Nms_per_rad, "gains.Kv_motor_Nms_per_rad")});
  }
};

template <class T, int N>
struct PassivityBasedEvaluation {
  TrajectorySample<T, N> desired{};
  Vec<T, N> q_md = Vec<T, N>::Zero();    // motor reference [rad]
  Vec<T, N> dq_md = Vec<T, N>::Zero();
  Vec<T, N> ddq_md = Vec<T, N>::Zero();
  Vec<T, N> s_l = Vec<T, N>::Zero();     // [rad/s]
  Vec<T, N> s_m = Vec<T, N>::Zero();     // [rad/s]
  Vec<T, N> spring_error_rad = Vec<T, N>::Zero();  // e_m - e_l
  T V = T(0);             // the Lyapunov function above, on the controller's model [J]
  T Vdot_claimed = T(0);  // its rate if the model is exact [W]
  Vec<T, N> friction_feedforward_Nm = Vec<T, N>::Zero();  // at q_md' (set_friction_compensation)
  Vec<T, N> tau_Nm = Vec<T, N>::Zero();
};

template <FlexibleJointModel Model>
class PassivityBasedController
    : public ModelBasedLaw<PassivityBasedController<Model>, Model,
                           PassivityBasedGains<typename Model::Scalar, Model::kDof>,
                           PassivityBasedEvaluation<typename Model::Scalar, Model::kDof>> {
  using Base = ModelBasedLaw<PassivityBasedController<Model>, Model,
                             PassivityBasedGains<typename Model::Scalar, Model::kDof>,
                             PassivityBasedEvaluation<typename Model::Scalar, Model::kDof>>;

 public:
  using typename Base::Evaluation;
  using typename Base::Gains;
  using typename Base::Measurement;
  using typename Base::T;
  using Base::N;

  PassivityBasedController(const Model& model, const DesiredTrajectory<T, N>& trajectory,
                           const Gains& gains, T period_s)
      : Base(model, trajectory, gains, period_s) {}

  Evaluation evaluate(const Measurement& y, const RunTime<T>& t) const {
    Evaluation e;
    e.desired = trajectory_.sample(t);
    const auto& d = e.desired;
    const Vec<T, N>& L = gains_.Lambda_per_s;
    const Vec<T, N>& K = model_.stiffness_Nm_per_rad;
    const Vec<T, N>& J = model_.motor_inertia_kgm2;
    const LinkMotion<T, N> lm = link_acceleration_and_jerk(model_, y);

    // The link reference velocity q_r' and its derivatives up to q_r'''' (Taylor jets).
    const Vec<T, N> e_l = y.ql_rad - d.q_rad;
    const Vec<T, N> de_l = y.dql_rad_s - d.dq_rad_s;
    const Vec<T, N> dde_l = lm.ddq_rad_s2 - d.ddq_rad_s2;
    const Vec<T, N> d3e_l = lm.d3q_rad_s3 - d.d3q_rad_s3;
    const Vec<T, N> v0 = d.dq_rad_s - L.cwiseProduct(e_l);      // q_r'
    const Vec<T, N> v1 = d.ddq_rad_s2 - L.cwiseProduct(de_l);   // q_r''
    const Vec<T, N> v2 = d.d3q_rad_s3 - L.cwiseProduct(dde_l);  // q_r'''
    const Vec<T, N> v3 = d.d4q_rad_s4 - L.cwiseProduct(d3e_l);  // q_r''''
    using J2 = Jet<T, 2>;
    Vec<J2, N> q, dq, v, a;
    for (int i = 0; i < N; ++i) {
      q(i) = J2::from_derivatives(y.ql_rad(i), y.dql_rad_s(i), lm.ddq_rad_s2(i));
      dq(i) = J2::from_derivatives(y.dql_rad_s(i), lm.ddq_rad_s2(i), lm.d3q_rad_s3(i));
      v(i) = J2::from_derivatives(v0(i), v1(i), v2(i));
      a(i) = J2::from_derivatives(v1(i), v2(i), v3(i));
    }
    const Vec<J2, N> ytheta = detail::regressor_times_theta(model_, q, dq, v, a);
    e.s_l = y.dql_rad_s - v0;
    const Vec<T, N> ds_l = lm.ddq_rad_s2 - v1;
    const Vec<T, N> dds_l = lm.d3q_rad_s3 - v2;
    const Vec<T, N>& Kv_l = gains_.Kv_link_Nms_per_rad;
    Vec<T, N> r, dr, ddr;
    for (int i = 0; i < N; ++i) {
      r(i) = ytheta(i).c[0] - Kv_l(i) * e.s_l(i);
      dr(i) = ytheta(i).c[1] - Kv_l(i) * ds_l(i);
      ddr(i) = T(2) * ytheta(i).c[2] - Kv_l(i) * dds_l(i);
    }
    const Vec<T, N> k_inv = K.cwiseInverse();
    e.q_md = d.q_rad + k_inv.cwiseProduct(r);
    e.dq_md = d.dq_rad_s + k_inv.cwiseProduct(dr);
    e.ddq_md = d.ddq_rad_s2 + k_inv.cwiseProduct(ddr);

    const Vec<T, N> e_m = y.qm_rad - e.q_md;
    const Vec<T, N> de_m = y.dqm_rad_s - e.dq_md;
    const Vec<T, N> ddq_mr = e.ddq_md - L.cwiseProduct(de_m);
    e.s_m = de_m + L.cwiseProduct(e_m);
    e.spring_error_rad = e_m - e_l;
    e.friction_feedforward_Nm = this->friction_feedforward_Nm(e.dq_md);
    e.tau_Nm = J.cwiseProduct(ddq_mr) + r - gains_.Kv_motor_Nms_per_rad.cwiseProduct(e.s_m) +
               e.friction_feedforward_Nm;

    const Vec<T, N> Kz = K.cwiseProduct(e.spring_error_rad);
    e.V = T(0.5) * (e.s_l.dot(lm.inertia * e.s_l) + e.s_m.dot(J.cwiseProduct(e.s_m)) +
                    e.spring_error_rad.dot(Kz));
    e.Vdot_claimed = -(e.s_l.dot(Kv_l.cwiseProduct(e.s_l)) +
                       e.s_m.dot(gains_.Kv_motor_Nms_per_rad.cwiseProduct(e.s_m)) +
                       e.spring_error_rad.dot(L.cwiseProduct(Kz)));
    return e;
  }

 private:
  using Base::gains_;
  using Base::model_;
  using Base::trajectory_;
};

}  // namespace fj
