#pragma once
// The paper's adaptive tracking law (11) with its adaptation laws (docs/derivation.md,
// section "Adaptive law"). Unknown: theta, J_e = diag(J), K_e = diag(K).
//   q_md^ = W_d theta^ / r + q_ld,   q_md^' = W_d' theta^ / r + q_ld'   (r replaces K)
//   s_l   = e_l' + Lambda_l e_l,     s_m^ = (q_m' - q_md^') + Lambda_m (q_m - q_md^)
//   theta^' = Gamma_theta W_l' s_l
//   h_m   = Lambda_m q_m' - (q_ld'' + Lambda_m q_ld') - (W_d'' + Lambda_m W_d') theta^ / r
//           - (W_d' + Lambda_m W_d) theta^' / r          so that J s_m^' + Q K_e = H J_e + tau
//   Q = diag(q_m - q_l), H = diag(h_m)
//   tau_m = -Q K^ + H J^ + K_m s_m^
//   tau_l = s_l'W_l theta^ + s_l'Q K^ + s_l'K_l s_l
//   tau   = -tau_m - (1 + k) s_m^ tau_l / (|s_m^|^2 + eps)
//   K^' = Gamma_K Q (s_l - s_m^),  J^' = Gamma_J H s_m^,  k' as in (8) with s_m^,
// which gives V' = -s_l'K_l s_l - s_m^'K_m s_m^ (k != 0) for the V of Theorem 2.
//
// Discrete time: the estimates advance by explicit Euler over one period with the rates of the
// tick's evaluation (the same theta^' that entered h_m), and k as in KState.
#include "fj/config_status.hpp"
#include "fj/control/k_state.hpp"
#include "fj/control/measurement.hpp"
#include "fj/control/regressor_products.hpp"
#include "fj/control/tracking_gains.hpp"
#include "fj/math/checks.hpp"
#include "fj/model/flexible_joint_model.hpp"
#include "fj/trajectory/desired_trajectory.hpp"

namespace fj {

template <class T, int N, int P>
struct AdaptiveEvaluation {
  TrajectorySample<T, N> desired{};
  Vec<T, N> q_md_hat = Vec<T, N>::Zero();
  Vec<T, N> s_l = Vec<T, N>::Zero();
  Vec<T, N> s_m_hat = Vec<T, N>::Zero();
  Vec<T, N> h_m = Vec<T, N>::Zero();
  Vec<T, N> tau_m = Vec<T, N>::Zero();
  T tau_l = T(0);
  T k_energy_rate = T(0);
  Vec<T, P> dtheta_hat = Vec<T, P>::Zero();
  Vec<T, N> dJ_hat = Vec<T, N>::Zero();
  Vec<T, N> dK_hat = Vec<T, N>::Zero();
  Vec<T, N> tau_Nm = Vec<T, N>::Zero();
};

template <FlexibleJointModel Model>
class AdaptiveController {
 public:
  using T = typename Model::Scalar;
  static constexpr int N = Model::kDof;
  static constexpr int P = Model::kParams;
  using Measurement = JointMeasurement<T, N>;
  using Evaluation = AdaptiveEvaluation<T, N, P>;
  using Estimates = InitialEstimates<T, N, P>;

  // The adaptive law knows the model's structure (its regressor), not its parameters: of
  // `structure` only the kinematics are used (a serial chain's joints), never theta, J or K.
  AdaptiveController(const Model& structure, const DesiredTrajectory<T, N>& trajectory,
                     const TrackingGains<T, N>& gains, const AdaptationGains<T, N, P>& adaptation,
                     const Estimates& initial, T period_s)
      : structure_(structure), trajectory_(trajectory), gains_(gains), adaptation_(adaptation),
        initial_(initial), period_s_(period_s) {
    config_ = first_error({check_finite_positive(period_s, "control.period_s"),
                           trajectory.validate(), gains.validate(), adaptation.validate(),
                           initial.validate()});
    reset(initial, gains.k0);
  }
  // For models whose regressor has no data of its own (the one- and two-link arms).
  AdaptiveController(const DesiredTrajectory<T, N>& trajectory, const TrackingGains<T, N>& gains,
                     const AdaptationGains<T, N, P>& adaptation, const Estimates& initial,
                     T period_s)
      : AdaptiveController(Model{}, trajectory, gains, adaptation, initial, period_s) {}

  ConfigStatus config_status() const { return config_; }
  const DesiredTrajectory<T, N>& trajectory() const { return trajectory_; }
  /// Context: the firmware loop at a run start (LoopOptions::start_blend_s).
  void blend_start(const Vec<T, N>& q_l_rad, const RunTime<T>& t0, T duration_s) {
    trajectory_.blend_from(q_l_rad, t0, duration_s);
  }
  // The same from the arm's angles and velocities (DesiredTrajectory::blend_from).
  void blend_start(const Vec<T, N>& q_l_rad, const Vec<T, N>& dq_l_rad_s, const RunTime<T>& t0, T duration_s,
                   const Vec<T, N>& max_offset_rate_rad_s) {
    trajectory_.blend_from(q_l_rad, dq_l_rad_s, t0, duration_s, max_offset_rate_rad_s);
  }

  // Back to the configured initial estimates and k0; the firmware loop calls this when a run
  // starts.
  void restart() { reset(initial_, gains_.k0); }

  void reset(const Estimates& initial, T k0) {
    est_ = initial;
    k_.reset(k0);
    last_ = {};
  }

  const Estimates& estimates() const { return est_; }
  // Its initial stiffness estimate (the law adapts K; the loop sizes its limits once).
  Vec<T, N> nominal_stiffness_Nm_per_rad() const { return initial_.K_hat; }

  Evaluation evaluate(const Measurement& y, const RunTime<T>& t) const {
    Evaluation e;
    e.desired = trajectory_.sample(t);
    const auto& d = e.desired;
    // Products with W_d and W_l only (fj/control/regressor_products.hpp): O(N) on a serial chain.
    const DesiredRegressorAt<Model> w(structure_, d);
    const DesiredProducts<T, N> w_theta = w.times(est_.theta_hat);  // W_d theta^, W_d' theta^, W_d'' theta^
    const T inv_r = T(1) / adaptation_.r;
    const auto& L_l = gains_.Lambda_l;
    const auto& L_m = gains_.Lambda_m;

    e.q_md_hat = inv_r * w_theta.W_d_p + d.q_rad;
    const Vec<T, N> dq_md_hat = inv_r * w_theta.dW_d_p + d.dq_rad_s;
    const Vec<T, N> e_l = y.ql_rad - d.q_rad;
    const Vec<T, N> de_l = y.dql_rad_s - d.dq_rad_s;
    e.s_l = de_l + L_l * e_l;
    e.s_m_hat = (y.dqm_rad_s - dq_md_hat) + L_m * (y.qm_rad - e.q_md_hat);

    const Vec<T, N> dq_rl = -d.dq_rad_s + L_l * e_l;
    const Vec<T, N> ddq_rl = -d.ddq_rad_s2 + L_l * de_l;
    const LinkRegressorAt<Model> W_l(structure_, y.ql_rad, y.dql_rad_s, dq_rl, ddq_rl, T(-1));
    e.dtheta_hat = adaptation_.Gamma_theta * W_l.transpose_times(e.s_l);
    const DesiredProducts<T, N> w_dtheta = w.times_first_order(e.dtheta_hat);

    e.h_m = L_m * y.dqm_rad_s - (d.ddq_rad_s2 + L_m * d.dq_rad_s) -
            inv_r * (w_theta.ddW_d_p + L_m * w_theta.dW_d_p) -
            inv_r * (w_dtheta.dW_d_p + L_m * w_dtheta.W_d_p);
    const Vec<T, N> deflection_rad = y.qm_rad - y.ql_rad;  // diagonal of Q_ml

    e.tau_m = -deflection_rad.cwiseProduct(est_.K_hat) + e.h_m.cwiseProduct(est_.J_hat) +
              gains_.K_m * e.s_m_hat;
    e.tau_l = e.s_l.dot(W_l.times(est_.theta_hat)) +
              e.s_l.dot(deflection_rad.cwiseProduct(est_.K_hat)) +
              e.s_l.dot(gains_.K_l * e.s_l);
    const T ns = e.s_m_hat.squaredNorm();
    const T k = k_.k();
    e.tau_Nm = -e.tau_m - ((T(1) + k) * e.tau_l / (ns + gains_.epsilon)) * e.s_m_hat;
    e.k_energy_rate = KState<T>::energy_rate(k, e.tau_l, ns, gains_.epsilon);
    e.dK_hat = adaptation_.Gamma_K * deflection_rad.cwiseProduct(e.s_l - e.s_m_hat);
    e.dJ_hat = adaptation_.Gamma_J * e.h_m.cwiseProduct(e.s_m_hat);
    return e;
  }

  TorqueCommand<T, N> step(const Measurement& y, const RunTime<T>& t) {
    TorqueCommand<T, N> cmd;
    if (!config_.ok()) {
      cmd.fault = StepFault::kInvalidConfig;
      return cmd;
    }
    if (!y.finite() || !t.finite()) {
      cmd.fault = StepFault::kNonFiniteMeasurement;
      return cmd;
    }
    const Evaluation e = evaluate(y, t);
    if (!all_finite(e.tau_Nm) || !all_finite(e.dtheta_hat) || !all_finite(e.dJ_hat) ||
        !all_finite(e.dK_hat) || !std::isfinite(e.k_energy_rate)) {
      cmd.fault = StepFault::kNonFiniteCommand;
      return cmd;
    }
    last_ = e;
    est_.theta_hat += period_s_ * e.dtheta_hat;
    est_.J_hat += period_s_ * e.dJ_hat;
    est_.K_hat += period_s_ * e.dK_hat;
    k_.integrate(e.k_energy_rate, gains_.delta, period_s_, gains_.k_integration);
    cmd.tau_Nm = e.tau_Nm;
    return cmd;
  }

  const Evaluation& last() const { return last_; }
  const KStatus<T>& k_status() const { return k_.status(); }
  const TrackingGains<T, N>& gains() const { return gains_; }
  const AdaptationGains<T, N, P>& adaptation() const { return adaptation_; }
  T period_s() const { return period_s_; }

 private:
  Model structure_;
  DesiredTrajectory<T, N> trajectory_;
  TrackingGains<T, N> gains_;
  AdaptationGains<T, N, P> adaptation_;
  Estimates initial_;
  T period_s_;
  ConfigStatus config_{};
  Estimates est_{};
  KState<T> k_{};
  Evaluation last_{};
};

}  // namespace fj
