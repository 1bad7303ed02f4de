#pragma once
// The paper's nonadaptive tracking law (7)-(8), with the spring-term signs that make its own
// Lyapunov argument hold (docs/derivation.md, section "Nonadaptive law"):
//   q_md   = K^-1 W_d theta + q_ld   (and its two derivatives, exact, from jets)
//   s_l    = e_l' + Lambda_l e_l,    s_m = e_m' + Lambda_m e_m
//   q_rl'  = -q_ld' + Lambda_l e_l,  q_rl'' = -q_ld'' + Lambda_l e_l'
//   W_l theta = M(q_l) q_rl'' + C(q_l, q_l') q_rl' - G(q_l)
//   tau_m  = J(-q_md'' + Lambda_m e_m') - K(q_m - q_l) + K_m s_m
//   tau_l  = s_l'W_l theta + s_l'K_l s_l + s_l'K(q_m - q_l)           (a scalar)
//   tau    = -tau_m - (1 + k) s_m tau_l / (|s_m|^2 + eps)
//   k'     = (1/k) tau_l (k |s_m|^2 - eps) / (|s_m|^2 + eps)   (k != 0),  delta (k = 0)
// so that V = s_l'M s_l/2 + s_m'J s_m/2 + k^2/2 has V' = -s_l'K_l s_l - s_m'K_m s_m for k != 0.
//
// Discrete time: step(measurement, t) evaluates the law at the tick's sample and then advances
// k over one period (KState, energy form). Allocation-free; no exceptions; bounded time.
#include "fj/config_status.hpp"
#include "fj/control/checked_step.hpp"
#include "fj/control/regressor_products.hpp"
#include "fj/control/k_state.hpp"
#include "fj/control/measurement.hpp"
#include "fj/control/tracking_gains.hpp"
#include "fj/math/checks.hpp"
#include "fj/model/flexible_joint_model.hpp"
#include "fj/trajectory/desired_trajectory.hpp"

namespace fj {

template <class T, int N>
struct NonadaptiveEvaluation {
  TrajectorySample<T, N> desired{};
  Vec<T, N> q_md = Vec<T, N>::Zero();
  Vec<T, N> dq_md = Vec<T, N>::Zero();
  Vec<T, N> ddq_md = Vec<T, N>::Zero();
  Vec<T, N> s_l = Vec<T, N>::Zero();
  Vec<T, N> s_m = Vec<T, N>::Zero();
  Vec<T, N> tau_m = Vec<T, N>::Zero();
  T tau_l = T(0);
  T k_energy_rate = T(0);  // g = d/dt (k^2/2)
  Vec<T, N> tau_Nm = Vec<T, N>::Zero();
};

template <FlexibleJointModel Model>
class NonadaptiveController {
 public:
  using T = typename Model::Scalar;
  static constexpr int N = Model::kDof;
  using Measurement = JointMeasurement<T, N>;
  using Evaluation = NonadaptiveEvaluation<T, N>;

  NonadaptiveController(const Model& model, const DesiredTrajectory<T, N>& trajectory,
                        const TrackingGains<T, N>& gains, T period_s)
      : model_(model), trajectory_(trajectory), gains_(gains), period_s_(period_s) {
    config_ = first_error({check_finite_positive(period_s, "control.period_s"), check_model(model),
                           trajectory.validate(), gains.validate()});
    reset(gains.k0);
  }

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
  // Back to the configured initial state (k = gains.k0); the firmware loop calls this when a
  // run starts.
  void restart() { reset(gains_.k0); }
  void reset(T k0) {
    k_.reset(k0);
    last_ = {};
  }

  // The law at (measurement, t) with the current k; no state changes.
  Evaluation evaluate(const Measurement& y, const RunTime<T>& t) const {
    Evaluation e;
    e.desired = trajectory_.sample(t);
    const auto& d = e.desired;
    const DesiredProducts<T, N> w = DesiredRegressorAt<Model>(model_, d).times(model_.theta);
    const Vec<T, N> k_inv = model_.stiffness_Nm_per_rad.cwiseInverse();
    const Vec<T, N>& J = model_.motor_inertia_kgm2;
    e.q_md = k_inv.cwiseProduct(w.W_d_p) + d.q_rad;
    e.dq_md = k_inv.cwiseProduct(w.dW_d_p) + d.dq_rad_s;
    e.ddq_md = k_inv.cwiseProduct(w.ddW_d_p) + d.ddq_rad_s2;

    const Vec<T, N> e_l = y.ql_rad - d.q_rad;
    const Vec<T, N> de_l = y.dql_rad_s - d.dq_rad_s;
    const Vec<T, N> e_m = y.qm_rad - e.q_md;
    const Vec<T, N> de_m = y.dqm_rad_s - e.dq_md;
    e.s_l = de_l + gains_.Lambda_l * e_l;
    e.s_m = de_m + gains_.Lambda_m * e_m;

    const Vec<T, N> dq_rl = -d.dq_rad_s + gains_.Lambda_l * e_l;
    const Vec<T, N> ddq_rl = -d.ddq_rad_s2 + gains_.Lambda_l * de_l;
    const Vec<T, N> W_l_theta =
        LinkRegressorAt<Model>(model_, y.ql_rad, y.dql_rad_s, dq_rl, ddq_rl, T(-1)).times(model_.theta);
    const Vec<T, N> spring_Nm = model_.stiffness_Nm_per_rad.cwiseProduct(y.qm_rad - y.ql_rad);

    e.tau_m = J.cwiseProduct(-e.ddq_md + gains_.Lambda_m * de_m) - spring_Nm + gains_.K_m * e.s_m;
    e.tau_l = e.s_l.dot(W_l_theta) + e.s_l.dot(gains_.K_l * e.s_l) + e.s_l.dot(spring_Nm);
    const T ns = e.s_m.squaredNorm();
    const T k = k_.k();
    e.tau_Nm = -e.tau_m - ((T(1) + k) * e.tau_l / (ns + gains_.epsilon)) * e.s_m;
    e.k_energy_rate = KState<T>::energy_rate(k, e.tau_l, ns, gains_.epsilon);
    return e;
  }

  // One control tick: evaluate, then advance k by one period. A rejected input or a non-finite
  // result commands zero torque and leaves every state untouched.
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
    if (!all_finite(e.tau_Nm) || !std::isfinite(e.k_energy_rate)) {
      cmd.fault = StepFault::kNonFiniteCommand;
      return cmd;
    }
    last_ = e;
    k_.integrate(e.k_energy_rate, gains_.delta, period_s_, gains_.k_integration);
    cmd.tau_Nm = e.tau_Nm;
    return cmd;
  }

  const Evaluation& last() const { return last_; }
  const KStatus<T>& k_status() const { return k_.status(); }
  const Model& model() const { return model_; }
  Vec<T, N> nominal_stiffness_Nm_per_rad() const { return model_.stiffness_Nm_per_rad; }
  const TrackingGains<T, N>& gains() const { return gains_; }
  T period_s() const { return period_s_; }

 private:
  Model model_;
  DesiredTrajectory<T, N> trajectory_;
  TrackingGains<T, N> gains_;
  T period_s_;
  ConfigStatus config_{};
  KState<T> k_{};
  Evaluation last_{};
};

}  // namespace fj
