#pragma once
// Adaptive tracking for elastic joints with the link parameters theta unknown and K, J known
// (docs/derivation_adaptive_passivity.md). Measures q_l, q_l', q_m, q_m', like the other laws.
//
// Why this shape: the motor must follow a reference q_md whose first two derivatives the law can
// compute. With M(q) unknown, q_l'' is not computable, so q_md may depend on the link only through
// its position's filter states, never on q_l or q_l' directly (every other choice leaves a term
// M^-1 W theta~ that does not vanish with the tracking error). So the spring is the link's
// stiffness, and the link's damping comes from a low-pass of its position:
//   e   = q_l - q_ld,    x' = b (e - x),    lead = b (e - x)             (lead ~ e' below b)
//   q_md = q_ld + K^-1 (W_d theta_f + K_x x),    K_x = spring_share K
// so the spring torque is K (q_m - q_l) = W_d theta_f - (K - K_x) e - (K_x / b) lead + K e_m.
// The motor cancels the spring and follows q_md exactly (K and J known):
//   tau = J q_md'' + K (q_m - q_l) - J w^2 e_m - 2 J w e_m',   e_m = q_m - q_md.
// Adaptation (a gradient law on the desired regressor W_d, with box projection):
//   theta^' = -Gamma W_d' sigma,   sigma = e' + eps_c e - eps_v lead.
// q_md'' needs theta'', which would need q_l''; so q_md uses theta_f, theta^ through a
// critically damped second-order filter at a rad/s (theta_f'' = a^2 (theta^ - theta_f) -
// 2 a theta_f'), whose derivatives are states.
// What it guarantees (the derivation): along the closed loop, with de = e' and ^T a transpose,
//   V = de^T M de / 2 + e^T (K - K_x) e / 2 + lead^T (K_x / b^2) lead / 2 + eps_c e^T M de
//       - eps_v lead^T M de + e^T mu lead + theta~^T Gamma^-1 theta~ / 2 + (filter and motor terms)
// has its theta~ terms cancel exactly; the rest of V' is a quadratic form whose sign depends on
// the gains and the arm. Where it is negative definite (checked along the paper's trajectory by
// tests/baselines/adaptive_passivity_test.cpp; it fails there at twice the default Gamma), the
// tracking error converges to zero from initial conditions near the reference (a local result;
// the region is not estimated).
//
// Discrete time: every state advances over one period with the tick's inputs held: the two
// filters by their exact zero-order-hold solutions, theta^ by explicit Euler, then clamped to
// [theta_min, theta_max]. The first step after a restart starts x at the measured e (no lead
// kick) and theta_f at theta^(0).
#include <cmath>
#include <limits>
#include <type_traits>

#include "fj/config_status.hpp"
#include "fj/control/model_based_law.hpp"
#include "fj/control/regressor_products.hpp"
#include "fj/control/measurement.hpp"
#include "fj/math/checks.hpp"
#include "fj/model/flexible_joint_model.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/trajectory/desired_trajectory.hpp"

namespace fj {

template <class T, int N, int P>
struct AdaptivePassivityGains {
  // Defaults tuned on the paper's arm at 1 kHz from paper-case2's start (docs/derivation_
  // adaptive_passivity.md, "Gains"). The lead damps the link mode most near b = its frequency
  // (the damping is K_x b / (b^2 + w^2)); the link modes here are at 12-16 rad/s.
  Vec<T, N> lead_corner_rad_s = Vec<T, N>::Constant(T(16));    // b > 0
  Vec<T, N> spring_share = Vec<T, N>::Constant(T(0.7));        // K_x / K, in (0, 1)
  T cross_position_per_s = T(4);                               // eps_c >= 0
  T cross_lead = T(0.5);                                       // eps_v in (0, 1), eps_v b > eps_c
  // Gamma, per parameter (diagonal), in theta's units squared per (N m rad); 0 freezes a
  // parameter. The scenario builder uses adaptive_passivity_default_gamma<Model> (below).
  Vec<T, P> adaptation_gain = Vec<T, P>::Constant(T(0.3));
  T estimate_filter_rad_s = T(400);                            // a > 0
  Vec<T, N> motor_bandwidth_rad_s = Vec<T, N>::Constant(T(60));  // w > 0
  Vec<T, P> theta_hat0 = Vec<T, P>::Zero();
  // The projection's box; +-infinity: no bound. theta_min <= theta_hat0 <= theta_max.
  Vec<T, P> theta_min = Vec<T, P>::Constant(-std::numeric_limits<T>::infinity());
  Vec<T, P> theta_max = Vec<T, P>::Constant(std::numeric_limits<T>::infinity());

  ConfigStatus validate() const {
    const bool share_ok = all_finite(spring_share) && spring_share.minCoeff() > T(0) &&
                          spring_share.maxCoeff() < T(1);
    const bool lead_ok = std::isfinite(cross_lead) && cross_lead > T(0) && cross_lead < T(1);
    const bool cross_ok = std::isfinite(cross_position_per_s) && cross_position_per_s >= T(0) &&
                          cross_lead * lead_corner_rad_s.minCoeff() > cross_position_per_s;
    bool box_ok = true;
    for (int i = 0; i < P; ++i)
      box_ok = box_ok && !std::isnan(theta_min(i)) && !std::isnan(theta_max(i)) &&
               theta_min(i) <= theta_hat0(i) && theta_hat0(i) <= theta_max(i);
    return first_error(
        {check_all_positive(lead_corner_rad_s, "gains.lead_corner_rad_s"),
         share_ok ? ConfigStatus{} : ConfigStatus{ConfigError::kOutOfRange, "gains.spring_share"},
         lead_ok ? ConfigStatus{} : ConfigStatus{ConfigError::kOutOfRange, "gains.cross_lead"},
         cross_ok ? ConfigStatus{}
                  : ConfigStatus{ConfigError::kOutOfRange, "gains.cross_position_per_s"},
         check_all_non_negative(adaptation_gain, "gains.adaptation_gain"),
         check_finite_positive(estimate_filter_rad_s, "gains.estimate_filter_rad_s"),
         check_all_positive(motor_bandwidth_rad_s, "gains.motor_bandwidth_rad_s"),
         check_finite(theta_hat0, "gains.theta_hat0"),
         box_ok ? ConfigStatus{} : ConfigStatus{ConfigError::kOutOfRange, "gains.theta_min"}});
  }
};

// The default Gamma for a model (Gamma's units are theta's, so it depends on the model's
// parametrisation). The two-link arm's, from a random search on paper-case2 (60 s from theta^ = 0)
// among the gains the certificate accepts (docs/derivation_adaptive_passivity.md, "Gains"):
// [1.6, 4, 2.4] for its inertial a1..a3, 12 for its gravity a4, a5. Any other model: 0.3 per
// parameter (12 for gravity columns), not tuned: on the 7-joint iiwa's move from theta^ = 0 it
// tracks to 9.7e-3 rad (worst link, 5 s) where 2 per parameter diverges within 0.5 s
// (docs/robots.md).
template <FlexibleJointModel Model>
Vec<typename Model::Scalar, Model::kParams> adaptive_passivity_default_gamma() {
  using T = typename Model::Scalar;
  Vec<T, Model::kParams> g = Vec<T, Model::kParams>::Constant(T(0.3));
  if constexpr (HasGravityColumns<Model>)
    for (const int c : Model::kGravityParams) g(c) = T(12);
  if constexpr (std::is_same_v<Model, TwoLinkPlanarArm<T>>) g.template head<3>() << T(1.6), T(4), T(2.4);
  return g;
}

// The law's own states (what restart resets; a continuous-time run integrates their rates).
template <class T, int N, int P>
struct AdaptivePassivityState {
  Vec<T, N> link_filter_rad = Vec<T, N>::Zero();  // x, the low-pass of e
  Vec<T, P> theta_hat = Vec<T, P>::Zero();
  Vec<T, P> theta_f = Vec<T, P>::Zero();          // theta^ filtered
  Vec<T, P> dtheta_f = Vec<T, P>::Zero();
};

template <class T, int N, int P>
struct AdaptivePassivityEvaluation {
  TrajectorySample<T, N> desired{};
  Vec<T, N> e_l_rad = Vec<T, N>::Zero();    // q_l - q_ld
  Vec<T, N> lead_rad_s = Vec<T, N>::Zero(); // b (e - x) = x'
  Vec<T, N> sigma_rad_s = Vec<T, N>::Zero();  // the adaptation's signal
  Vec<T, N> q_md = Vec<T, N>::Zero();       // motor reference [rad]
  Vec<T, N> dq_md = Vec<T, N>::Zero();
  Vec<T, N> ddq_md = Vec<T, N>::Zero();
  Vec<T, N> e_m_rad = Vec<T, N>::Zero();    // q_m - q_md
  Vec<T, P> dtheta_hat = Vec<T, P>::Zero(); // before projection
  Vec<T, P> ddtheta_f = Vec<T, P>::Zero();
  Vec<T, N> friction_feedforward_Nm = Vec<T, N>::Zero();  // at q_md' (set_friction_compensation)
  Vec<T, N> tau_Nm = Vec<T, N>::Zero();
};

template <FlexibleJointModel Model>
class AdaptivePassivityController
    : public ModelBasedLaw<AdaptivePassivityController<Model>, Model,
                           AdaptivePassivityGains<typename Model::Scalar, Model::kDof, Model::kParams>,
                           AdaptivePassivityEvaluation<typename Model::Scalar, Model::kDof,
                                                       Model::kParams>> {
  using Base = ModelBasedLaw<AdaptivePassivityController<Model>, Model,
                             AdaptivePassivityGains<typename Model::Scalar, Model::kDof, Model::kParams>,
                             AdaptivePassivityEvaluation<typename Model::Scalar, Model::kDof,
                                                         Model::kParams>>;

 public:
  using typename Base::Evaluation;
  using typename Base::Gains;
  using typename Base::Measurement;
  using typename Base::T;
  using Base::N;
  static constexpr int P = Model::kParams;
  using State = AdaptivePassivityState<T, N, P>;

  // Of `model` the law uses its structure (the regressor), K and J; never theta.
  AdaptivePassivityController(const Model& model, const DesiredTrajectory<T, N>& trajectory,
                              const Gains& gains, T period_s)
      : Base(model, trajectory, gains, period_s) {
    const T a = gains.estimate_filter_rad_s;
    filter_decay_ = std::exp(-a * period_s);
    for (int i = 0; i < N; ++i) lead_decay_(i) = std::exp(-gains.lead_corner_rad_s(i) * period_s);
    restart();
  }

  void restart() {
    Base::restart();
    state_ = {};
    state_.theta_hat = gains_.theta_hat0;
    state_.theta_f = gains_.theta_hat0;
    primed_ = false;
  }

  // The law at its current states.
  Evaluation evaluate(const Measurement& y, const RunTime<T>& t) const { return evaluate_at(y, t, state_); }

  // The law at given states (a continuous-time run integrates: x' = lead, theta^' = dtheta_hat
  // (inside the box), theta_f' = dtheta_f, dtheta_f' = ddtheta_f).
  Evaluation evaluate_at(const Measurement& y, const RunTime<T>& t, const State& s) const {
    Evaluation ev;
    ev.desired = trajectory_.sample(t);
    const auto& d = ev.desired;
    const Vec<T, N>& K = model_.stiffness_Nm_per_rad;
    const Vec<T, N>& J = model_.motor_inertia_kgm2;
    const Vec<T, N>& b = gains_.lead_corner_rad_s;
    const T a = gains_.estimate_filter_rad_s;
    const Vec<T, N> K_x = gains_.spring_share.cwiseProduct(K);

    ev.e_l_rad = y.ql_rad - d.q_rad;
    const Vec<T, N> de = y.dql_rad_s - d.dq_rad_s;
    ev.lead_rad_s = b.cwiseProduct(ev.e_l_rad - s.link_filter_rad);
    const Vec<T, N> ddx = b.cwiseProduct(de - ev.lead_rad_s);
    ev.ddtheta_f = a * a * (s.theta_hat - s.theta_f) - T(2) * a * s.dtheta_f;

    const DesiredRegressorAt<Model> w_d(model_, d);
    const DesiredProducts<T, N> p0 = w_d.times(s.theta_f);
    const DesiredProducts<T, N> p1 = w_d.times_first_order(s.dtheta_f);
    const LinkRegressorAt<Model> w_now(model_, d.q_rad, d.dq_rad_s, d.dq_rad_s, d.ddq_rad_s2, T(1));
    const Vec<T, N> w = p0.W_d_p + K_x.cwiseProduct(s.link_filter_rad);
    const Vec<T, N> dw = p0.dW_d_p + p1.W_d_p + K_x.cwiseProduct(ev.lead_rad_s);
    const Vec<T, N> ddw =
        p0.ddW_d_p + T(2) * p1.dW_d_p + w_now.times(ev.ddtheta_f) + K_x.cwiseProduct(ddx);
    const Vec<T, N> k_inv = K.cwiseInverse();
    ev.q_md = d.q_rad + k_inv.cwiseProduct(w);
    ev.dq_md = d.dq_rad_s + k_inv.cwiseProduct(dw);
    ev.ddq_md = d.ddq_rad_s2 + k_inv.cwiseProduct(ddw);

    ev.e_m_rad = y.qm_rad - ev.q_md;
    const Vec<T, N> de_m = y.dqm_rad_s - ev.dq_md;
    const Vec<T, N>& wm = gains_.motor_bandwidth_rad_s;
    ev.tau_Nm = J.cwiseProduct(ev.ddq_md) + K.cwiseProduct(y.qm_rad - y.ql_rad) -
                J.cwiseProduct(wm.cwiseAbs2()).cwiseProduct(ev.e_m_rad) -
                T(2) * J.cwiseProduct(wm).cwiseProduct(de_m);
    ev.friction_feedforward_Nm = this->friction_feedforward_Nm(ev.dq_md);
    ev.tau_Nm += ev.friction_feedforward_Nm;

    ev.sigma_rad_s = de + gains_.cross_position_per_s * ev.e_l_rad - gains_.cross_lead * ev.lead_rad_s;
    ev.dtheta_hat = -gains_.adaptation_gain.cwiseProduct(w_now.transpose_times(ev.sigma_rad_s));
    return ev;
  }

  // The law's step (checked_step's contract; a non-finite rate of a state counts as a non-finite
  // command); on success its states advance over one period.
  TorqueCommand<T, N> step(const Measurement& y, const RunTime<T>& t) {
    if (!primed_ && config_.ok() && y.finite() && t.finite())
      state_.link_filter_rad = y.ql_rad - trajectory_.sample(t).q_rad;
    const auto law = [this](const Measurement& m, const RunTime<T>& at) {
      Evaluation ev = evaluate(m, at);
      if (!all_finite(ev.dtheta_hat) || !all_finite(ev.ddtheta_f))
        ev.tau_Nm(0) = std::numeric_limits<T>::quiet_NaN();
      return ev;
    };
    const TorqueCommand<T, N> cmd = checked_step(config_, y, t, law, last_);
    if (cmd.fault != StepFault::kNone) return cmd;
    primed_ = true;
    advance(last_);
    return cmd;
  }

  const State& state() const { return state_; }

 private:
  void advance(const Evaluation& ev) {
    const T h = period_s_;
    const T a = gains_.estimate_filter_rad_s;
    // x' = b (e - x) with e held: x -> e + (x - e) exp(-b h).
    state_.link_filter_rad =
        ev.e_l_rad + (state_.link_filter_rad - ev.e_l_rad).cwiseProduct(lead_decay_);
    // The critically damped filter with theta^ held: with u = theta_f - theta^, v = theta_f',
    //   u(h) = exp(-a h) ((1 + a h) u + h v),   v(h) = exp(-a h) (-a^2 h u + (1 - a h) v).
    const Vec<T, P> u = state_.theta_f - state_.theta_hat;
    const Vec<T, P> v = state_.dtheta_f;
    state_.theta_f = state_.theta_hat + filter_decay_ * ((T(1) + a * h) * u + h * v);
    state_.dtheta_f = filter_decay_ * (-a * a * h * u + (T(1) - a * h) * v);
    state_.theta_hat = (state_.theta_hat + h * ev.dtheta_hat)
                           .cwiseMax(gains_.theta_min)
                           .cwiseMin(gains_.theta_max);
  }

  State state_{};
  bool primed_ = false;
  T filter_decay_ = T(0);
  Vec<T, N> lead_decay_ = Vec<T, N>::Zero();
  using Base::config_;
  using Base::gains_;
  using Base::last_;
  using Base::model_;
  using Base::period_s_;
  using Base::trajectory_;
};

}  // namespace fj
