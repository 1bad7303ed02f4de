#pragma once
// Joint-torque feedback in the DLR style (Albu-Schaeffer, Ott & Hirzinger, IJRR 26(1), 2007;
// Ott et al., IEEE T-RO 24(2), 2008), with a motor PD on the inverse-dynamics motor reference
// for tracking (docs/derivation_passivity.md, section "Torque feedback"). The joint torque is
// computed from the encoders, tau_j = K (q_m - q_l); nothing else is measured beyond q_m'.
//   tau_d = M(q_ld) q_ld'' + C(q_ld, q_ld') q_ld' + G(q_ld) = W_d theta   (desired joint torque)
//   q_md  = q_ld + K^-1 tau_d                    (and its two derivatives, exact, from jets)
//   w     = J_theta q_md'' + tau_d - Kp (q_m - q_md) - Kd (q_m' - q_md')
//   tau   = J J_theta^-1 w + (I - J J_theta^-1) tau_j
// The torque loop makes the motor answer as J_theta q_m'' + tau_j = w: a rotor of inertia
// J_theta = inertia_ratio * J (motor friction scaled by the same ratio).
// What it guarantees: with a constant reference (regulation) and the model exact,
//   V = q_l''M q_l'/2 + q_m''J_theta q_m'/2 + (q_m - q_l)'K (q_m - q_l)/2 + U(q_l)
//       + (q_m - q_md)'Kp (q_m - q_md)/2 - q_m' G(q_ld)   (up to a constant)
// has V' = -q_m''Kd q_m' <= 0; the set point is globally asymptotically stable when
// Kp K / (Kp + K) exceeds the gravity gradient bound (Tomei's condition, joint-wise here).
// For tracking it guarantees nothing global: the reference is an exact solution of the model
// and the error dynamics are locally stable, so the error is small near the reference only.
// Stateless.
#include "fj/config_status.hpp"
#include "fj/control/model_based_law.hpp"
#include "fj/control/regressor_products.hpp"
#include "fj/control/k_state.hpp"
#include "fj/control/measurement.hpp"
#include "fj/math/checks.hpp"
#include "fj/model/flexible_joint_model.hpp"
#include "fj/trajectory/desired_trajectory.hpp"

namespace fj {

template <class T, int N>
struct TorqueFeedbackGains {
  // Defaults (docs/derivation_passivity.md, "Gains"): the motor answers as a rotor of a fifth of
  // its inertia; with J = 0.1 kg m^2 the motor loop is at sqrt(Kp / J_theta) = 100 rad/s with
  // damping ratio 1.25 (overdamped: the link mode is damped only through the motor).
  Vec<T, N> inertia_ratio = Vec<T, N>::Constant(T(0.2));        // J_theta / J, in (0, 1]
  Vec<T, N> Kp_Nm_per_rad = Vec<T, N>::Constant(T(200));        // > 0
  Vec<T, N> Kd_Nms_per_rad = Vec<T, N>::Constant(T(5));       // > 0

  ConfigStatus validate() const {
    const bool ratio_ok = all_finite(inertia_ratio) && inertia_ratio.minCoeff() > T(0) &&
                          inertia_ratio.maxCoeff() <= T(1);
    return first_error({ratio_ok ? ConfigStatus{}
                                 : ConfigStatus{ConfigError::kOutOfRange, "gains.inertia_ratio"},
                        check_all_positive(Kp_Nm_per_rad, "gains.Kp_Nm_per_rad"),
                        check_all_positive(Kd_Nms_per_rad, "gains.Kd_Nms_per_rad")});
  }
};

template <class T, int N>
struct TorqueFeedbackEvaluation {
  TrajectorySample<T, N> desired{};
  Vec<T, N> q_md = Vec<T, N>::Zero();         // motor reference [rad]
  Vec<T, N> dq_md = Vec<T, N>::Zero();
  Vec<T, N> tau_joint_Nm = Vec<T, N>::Zero();     // K (q_m - q_l)
  Vec<T, N> tau_joint_d_Nm = Vec<T, N>::Zero();   // desired joint torque
  T V_regulation = T(0);  // V above with the current reference as set point [J]; a Lyapunov
                          // function only while the reference is at rest
  Vec<T, N> tau_Nm = Vec<T, N>::Zero();
};

template <FlexibleJointModel Model>
class TorqueFeedbackController
    : public ModelBasedLaw<TorqueFeedbackController<Model>, Model,
                           TorqueFeedbackGains<typename Model::Scalar, Model::kDof>,
                           TorqueFeedbackEvaluation<typename Model::Scalar, Model::kDof>> {
  using Base = ModelBasedLaw<TorqueFeedbackController<Model>, Model,
                             TorqueFeedbackGains<typename Model::Scalar, Model::kDof>,
                             TorqueFeedbackEvaluation<typename Model::Scalar, Model::kDof>>;

 public:
  using typename Base::Evaluation;
  using typename Base::Gains;
  using typename Base::Measurement;
  using typename Base::T;
  using Base::N;

  TorqueFeedbackController(const Model& model, const DesiredTrajectory<T, N>& trajectory,
                           const Gains& gains, T period_s)
      : Base(model, trajectory, gains, period_s) {}

  Evaluation evaluate(const Measurement& y, T t_s) const {
    Evaluation e;
    e.desired = trajectory_.sample(t_s);
    const auto& d = e.desired;
    const DesiredProducts<T, N> w_d = DesiredRegressorAt<Model>(model_, d).times(model_.theta);
    const Vec<T, N>& K = model_.stiffness_Nm_per_rad;
    const Vec<T, N>& J = model_.motor_inertia_kgm2;
    const Vec<T, N> k_inv = K.cwiseInverse();
    e.tau_joint_d_Nm = w_d.W_d_p;
    e.q_md = d.q_rad + k_inv.cwiseProduct(e.tau_joint_d_Nm);
    e.dq_md = d.dq_rad_s + k_inv.cwiseProduct(w_d.dW_d_p);
    const Vec<T, N> ddq_md = d.ddq_rad_s2 + k_inv.cwiseProduct(w_d.ddW_d_p);
    e.tau_joint_Nm = K.cwiseProduct(y.qm_rad - y.ql_rad);

    const Vec<T, N> J_theta = gains_.inertia_ratio.cwiseProduct(J);
    const Vec<T, N> e_m = y.qm_rad - e.q_md;
    const Vec<T, N> de_m = y.dqm_rad_s - e.dq_md;
    const Vec<T, N> w = J_theta.cwiseProduct(ddq_md) + e.tau_joint_d_Nm -
                        gains_.Kp_Nm_per_rad.cwiseProduct(e_m) -
                        gains_.Kd_Nms_per_rad.cwiseProduct(de_m);
    const Vec<T, N> gain = J.cwiseQuotient(J_theta);  // J J_theta^-1 >= 1
    e.tau_Nm = gain.cwiseProduct(w) + (Vec<T, N>::Ones() - gain).cwiseProduct(e.tau_joint_Nm);

    const Vec<T, N> defl = y.qm_rad - y.ql_rad;
    e.V_regulation =
        T(0.5) * (y.dql_rad_s.dot(model_.inertia(y.ql_rad) * y.dql_rad_s) +
                  y.dqm_rad_s.dot(J_theta.cwiseProduct(y.dqm_rad_s)) + defl.dot(K.cwiseProduct(defl)) +
                  e_m.dot(gains_.Kp_Nm_per_rad.cwiseProduct(e_m))) +
        model_.potential_energy_J(y.ql_rad) - y.qm_rad.dot(model_.gravity(d.q_rad));
    return e;
  }

 private:
  using Base::gains_;
  using Base::model_;
  using Base::trajectory_;
};

}  // namespace fj
