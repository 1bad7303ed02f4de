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
//
// Two options for a model known only roughly (docs/derivation_passivity.md, section 2.1), both
// off by default (the law above, stateless):
//   - a learned deflection offset: joint i's motor reference gains o_i = w_i theta_off_i, with
//     w_i the i-th row of W_d and
//       theta_off_i' = gamma_i (q_ld_i - q_l_i) w_i' / (1 + |w_i|^2),
//     so that o_i' ~ gamma_i (q_ld_i - q_l_i): integral action on the link error, in the span
//     of the model's own terms (the over-parametrisation K^-1 theta of Lozano & Brogliato).
//     o_i' and o_i'' enter q_md' and q_md'' (they need q_l', not q_l''; the normalisation's
//     own derivative is left out);
//   - link damping in the motor reference: q_md += c (q_ld' - q_l') (not differentiated: that
//     would need q_l'').
// With either on, V above is no longer a Lyapunov function; what they do is measured only.
//
// Motor friction (docs/derivation_passivity.md, section 2.2):
//   - a feed-forward from the model, at the motor reference's velocity q_md' (never the measured
//     q_m', which chatters through the sign function), added to tau unscaled
//     (ModelBasedLaw::set_friction_compensation);
//   - a friction observer (friction_observer_rad_s = w > 0 on a joint): the law integrates a
//     nominal, frictionless motor J_theta theta_n'' + tau_j = w and its PD acts on theta_n,
//     theta_n' instead of q_m, q_m'; the real motor is tied to the nominal one by
//       tau_f^ = J (3 w e' + 3 w^2 e + w^3 int e),   e = theta_n - q_m,
//     added to tau. Then J e'' = tau_f - tau_ff - tau_f^, so e''' + 3 w e'' + 3 w^2 e' + w^3 e
//     = (tau_f - tau_ff)' / J: e is the output of a Hurwitz filter (poles at -w) of the friction's
//     rate, e -> 0 under a constant friction, tau_f^ -> tau_f - tau_ff. The nominal loop
//     (theta_n, q_l) is the frictionless law's, coupled to the friction only through the port
//     (theta_n' - q_l', K e): in regulation V above with theta_n for q_m has
//     V' = -theta_n'Kd theta_n' + (theta_n' - q_l')'K e, so with no residual friction (e = 0) the
//     frictionless guarantee holds unchanged; with one, what it does is measured.
//     Discrete time: theta_n exactly over each period with theta_n'' (w and tau_j) held, int e
//     by Euler; the first step after a restart starts theta_n at the measured motor state.
#include "fj/config_status.hpp"
#include "fj/control/desired_regressor.hpp"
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
  // The options above the gains (>= 0; 0: off). Measured on the paper's arm at +-30 % model
  // error (docs/derivation_passivity.md, 2.1): gamma 5 with c = 0.03 s; without the damping,
  // the offset loop is unstable from gamma ~ 2 (the link mode is damped only through the motor).
  Vec<T, N> offset_gain_per_s = Vec<T, N>::Zero();   // gamma
  Vec<T, N> link_damping_s = Vec<T, N>::Zero();       // c
  // The friction observer's bandwidth w [rad/s] (>= 0; 0: off on that joint). Measured on
  // paper-case1 with motor Coulomb friction (docs/friction.md).
  Vec<T, N> friction_observer_rad_s = Vec<T, N>::Zero();

  bool learns_offset() const { return offset_gain_per_s.maxCoeff() > T(0); }
  bool observes_friction() const { return friction_observer_rad_s.maxCoeff() > T(0); }

  ConfigStatus validate() const {
    const bool ratio_ok = all_finite(inertia_ratio) && inertia_ratio.minCoeff() > T(0) &&
                          inertia_ratio.maxCoeff() <= T(1);
    return first_error({ratio_ok ? ConfigStatus{}
                                 : ConfigStatus{ConfigError::kOutOfRange, "gains.inertia_ratio"},
                        check_all_positive(Kp_Nm_per_rad, "gains.Kp_Nm_per_rad"),
                        check_all_positive(Kd_Nms_per_rad, "gains.Kd_Nms_per_rad"),
                        check_all_non_negative(offset_gain_per_s, "gains.offset_gain_per_s"),
                        check_all_non_negative(link_damping_s, "gains.link_damping_s"),
                        check_all_non_negative(friction_observer_rad_s, "gains.friction_observer_rad_s")});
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
  Vec<T, N> offset_rad = Vec<T, N>::Zero();  // the learned deflection offset o
  Vec<T, N> friction_feedforward_Nm = Vec<T, N>::Zero();  // the model's, at q_md'
  Vec<T, N> friction_estimate_Nm = Vec<T, N>::Zero();     // the observer's tau_f^
  Vec<T, N> observer_error_rad = Vec<T, N>::Zero();       // e = theta_n - q_m
  Vec<T, N> ddqm_nominal_rad_s2 = Vec<T, N>::Zero();      // theta_n''
};

// The friction observer's states (TorqueFeedbackController::observer_state).
template <class T, int N>
struct TorqueFeedbackObserverState {
  Vec<T, N> qm_nominal_rad = Vec<T, N>::Zero();        // theta_n
  Vec<T, N> dqm_nominal_rad_s = Vec<T, N>::Zero();     // theta_n'
  Vec<T, N> error_integral_rad_s = Vec<T, N>::Zero();  // int (theta_n - q_m) dt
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

  // The law's step; with the learned offset on, then (on success) one Euler step of its
  // parameters, at the rate the same evaluation found; with the observer on, its states advance
  // over one period.
  TorqueCommand<T, N> step(const Measurement& y, const RunTime<T>& t) {
    if (!gains_.learns_offset() && !gains_.observes_friction()) return Base::step(y, t);
    if (!primed_ && config_.ok() && y.finite() && t.finite()) observer_ = nominal_at(y);
    OffsetRate rate = OffsetRate::Zero();
    const TorqueCommand<T, N> cmd = checked_step(
        config_, y, t, [this, &rate](const Measurement& m, const RunTime<T>& at) { return evaluate_with(m, at, &rate); },
        last_);
    if (cmd.fault != StepFault::kNone) return cmd;
    primed_ = true;
    if (gains_.learns_offset()) offset_theta_ += period_s_ * rate;
    if (gains_.observes_friction()) advance_observer(last_);
    return cmd;
  }
  void restart() {
    Base::restart();
    offset_theta_.setZero();
    observer_ = {};
    primed_ = false;
  }
  const Mat<T, N, Model::kParams>& offset_parameters() const { return offset_theta_; }
  const TorqueFeedbackObserverState<T, N>& observer_state() const { return observer_; }

  Evaluation evaluate(const Measurement& y, const RunTime<T>& t) const { return evaluate_with(y, t, nullptr); }

 private:
  using OffsetRate = Mat<T, N, Model::kParams>;

  // The law; with the learned offset on, its parameters' rate into *rate when given.
  Evaluation evaluate_with(const Measurement& y, const RunTime<T>& t, OffsetRate* rate) const {
    Evaluation e;
    e.desired = trajectory_.sample(t);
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

    Vec<T, N> ddq_md_total = ddq_md;
    if (gains_.learns_offset()) add_learned_offset(y, d, e, ddq_md_total, rate);
    e.q_md += gains_.link_damping_s.cwiseProduct(d.dq_rad_s - y.dql_rad_s);

    // The motor state the PD acts on: the nominal motor's where the observer is on.
    const TorqueFeedbackObserverState<T, N> ob = primed_ ? observer_ : nominal_at(y);
    Vec<T, N> qm = y.qm_rad, dqm = y.dqm_rad_s;
    const Vec<T, N>& wo = gains_.friction_observer_rad_s;
    for (int i = 0; i < N; ++i)
      if (wo(i) > T(0)) {
        qm(i) = ob.qm_nominal_rad(i);
        dqm(i) = ob.dqm_nominal_rad_s(i);
      }
    const Vec<T, N> J_theta = gains_.inertia_ratio.cwiseProduct(J);
    const Vec<T, N> e_m = qm - e.q_md;
    const Vec<T, N> de_m = dqm - e.dq_md;
    const Vec<T, N> w = J_theta.cwiseProduct(ddq_md_total) + e.tau_joint_d_Nm -
                        gains_.Kp_Nm_per_rad.cwiseProduct(e_m) -
                        gains_.Kd_Nms_per_rad.cwiseProduct(de_m);
    const Vec<T, N> gain = J.cwiseQuotient(J_theta);  // J J_theta^-1 >= 1
    e.tau_Nm = gain.cwiseProduct(w) + (Vec<T, N>::Ones() - gain).cwiseProduct(e.tau_joint_Nm);
    e.friction_feedforward_Nm = this->friction_feedforward_Nm(e.dq_md);
    e.tau_Nm += e.friction_feedforward_Nm;
    if (gains_.observes_friction()) {
      e.ddqm_nominal_rad_s2 = (w - e.tau_joint_Nm).cwiseQuotient(J_theta);
      for (int i = 0; i < N; ++i) {
        if (!(wo(i) > T(0))) continue;
        const T err = ob.qm_nominal_rad(i) - y.qm_rad(i);
        const T derr = ob.dqm_nominal_rad_s(i) - y.dqm_rad_s(i);
        e.observer_error_rad(i) = err;
        e.friction_estimate_Nm(i) =
            J(i) * (T(3) * wo(i) * derr + T(3) * wo(i) * wo(i) * err +
                    wo(i) * wo(i) * wo(i) * ob.error_integral_rad_s(i));
      }
      e.tau_Nm += e.friction_estimate_Nm;
    }

    const Vec<T, N> defl = y.qm_rad - y.ql_rad;
    e.V_regulation =
        T(0.5) * (y.dql_rad_s.dot(model_.inertia(y.ql_rad) * y.dql_rad_s) +
                  dqm.dot(J_theta.cwiseProduct(dqm)) + defl.dot(K.cwiseProduct(defl)) +
                  e_m.dot(gains_.Kp_Nm_per_rad.cwiseProduct(e_m))) +
        model_.potential_energy_J(y.ql_rad) - qm.dot(model_.gravity(d.q_rad));
    return e;
  }

  static TorqueFeedbackObserverState<T, N> nominal_at(const Measurement& y) {
    TorqueFeedbackObserverState<T, N> s;
    s.qm_nominal_rad = y.qm_rad;
    s.dqm_nominal_rad_s = y.dqm_rad_s;
    return s;
  }

  // theta_n exactly with theta_n'' held over the period (the drive holds its torque the same
  // way); int e by Euler (e at the tick).
  void advance_observer(const Evaluation& e) {
    const T h = period_s_;
    observer_.error_integral_rad_s += h * e.observer_error_rad;
    observer_.qm_nominal_rad += h * observer_.dqm_nominal_rad_s + (h * h / T(2)) * e.ddqm_nominal_rad_s2;
    observer_.dqm_nominal_rad_s += h * e.ddqm_nominal_rad_s2;
  }

  // o = w theta_off per joint and its first two derivatives into q_md, q_md', q_md''; the
  // parameters' rate into *rate when given (step() integrates it).
  void add_learned_offset(const Measurement& y, const TrajectorySample<T, N>& d, Evaluation& e,
                          Vec<T, N>& ddq_md, OffsetRate* rate) const {
    using Row = Eigen::Matrix<T, 1, Model::kParams>;
    const auto r = desired_regressor(model_, d);
    for (int i = 0; i < N; ++i) {
      const Row w = r.W_d.row(i);
      const Row dw = r.dW_d.row(i);
      const Row th = offset_theta_.row(i);
      const T err = d.q_rad(i) - y.ql_rad(i);
      const T derr = d.dq_rad_s(i) - y.dql_rad_s(i);
      const T g = gains_.offset_gain_per_s(i) / (T(1) + w.squaredNorm());
      const Row dth = g * err * w;
      const Row ddth = g * (derr * w + err * dw);
      e.offset_rad(i) = w.dot(th);
      e.q_md(i) += e.offset_rad(i);
      e.dq_md(i) += dw.dot(th) + w.dot(dth);
      ddq_md(i) += r.ddW_d.row(i).dot(th) + T(2) * dw.dot(dth) + w.dot(ddth);
      if (rate != nullptr) rate->row(i) = dth;
    }
  }

  Mat<T, N, Model::kParams> offset_theta_ = Mat<T, N, Model::kParams>::Zero();
  TorqueFeedbackObserverState<T, N> observer_{};
  bool primed_ = false;
  using Base::config_;
  using Base::gains_;
  using Base::last_;
  using Base::period_s_;
  using Base::model_;
  using Base::trajectory_;
};

}  // namespace fj
