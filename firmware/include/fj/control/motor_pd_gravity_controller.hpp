#pragma once
// Tomei's motor-side PD with gravity compensation, a set-point regulator
// (docs/derivation_baselines.md, section 3):
//   q_m*  = q_ld + K^-1 G(q_ld)
//   tau   = -Kp (q_m - q_m*) - Kd q_m' + G(q_ld)
// It measures motor positions and velocities only (no link sensor). For a constant q_ld the
// equilibrium is q_l = q_ld, q_m = q_m*, and with Tomei's condition
//   lambda_min([[K, -K], [-K, K + Kp]]) > alpha = sup |dG/dq|
// it is globally asymptotically stable. On a moving trajectory it regulates to the current
// desired point (q_ld(t), its derivatives unused): expect a lag, not tracking.
//
// The condition is checked at construction with alpha = max(gains.gravity_gradient_bound, the
// model's own bound when fj::gravity_gradient_bound(model) exists); a violation is
// ConfigError::kOutOfRange on "gains.Kp".
#include <algorithm>

#include "fj/config_status.hpp"
#include "fj/control/checked_step.hpp"
#include "fj/control/gravity_gradient_bound.hpp"
#include "fj/control/k_state.hpp"
#include "fj/control/measurement.hpp"
#include "fj/math/checks.hpp"
#include "fj/model/flexible_joint_model.hpp"
#include "fj/trajectory/desired_trajectory.hpp"

namespace fj {

template <class T, int N>
struct MotorPdGains {
  SquareMat<T, N> Kp = T(50) * SquareMat<T, N>::Identity();  // [N m/rad], SPD
  SquareMat<T, N> Kd = T(5) * SquareMat<T, N>::Identity();   // [N m s/rad], SPD
  // alpha of Tomei's condition [N m/rad], >= 0; 0 means "use the model's own bound only".
  T gravity_gradient_bound_Nm_per_rad = T(0);

  ConfigStatus validate() const {
    return first_error(
        {check_spd(Kp, "gains.Kp"), check_spd(Kd, "gains.Kd"),
         !std::isfinite(gravity_gradient_bound_Nm_per_rad)
             ? ConfigStatus{ConfigError::kNonFinite, "gains.gravity_gradient_bound_Nm_per_rad"}
         : gravity_gradient_bound_Nm_per_rad < T(0)
             ? ConfigStatus{ConfigError::kOutOfRange, "gains.gravity_gradient_bound_Nm_per_rad"}
             : ConfigStatus{}});
  }
};

// Tomei's condition: [[K, -K], [-K, K + Kp]] - alpha I is positive definite.
template <class T, int N>
bool tomei_condition_holds(const SquareMat<T, N>& Kp, const Vec<T, N>& K, T alpha) {
  Mat<T, 2 * N, 2 * N> b = Mat<T, 2 * N, 2 * N>::Zero();
  const SquareMat<T, N> k = K.asDiagonal();
  b.template topLeftCorner<N, N>() = k;
  b.template topRightCorner<N, N>() = -k;
  b.template bottomLeftCorner<N, N>() = -k;
  b.template bottomRightCorner<N, N>() = k + Kp;
  b -= alpha * Mat<T, 2 * N, 2 * N>::Identity();
  return is_symmetric_positive_definite(b);
}

template <class T, int N>
struct MotorPdEvaluation {
  TrajectorySample<T, N> desired{};
  Vec<T, N> qm_star_rad = Vec<T, N>::Zero();
  Vec<T, N> gravity_Nm = Vec<T, N>::Zero();  // G(q_ld)
  Vec<T, N> tau_Nm = Vec<T, N>::Zero();
};

template <FlexibleJointModel Model>
class MotorPdGravityController {
 public:
  using T = typename Model::Scalar;
  static constexpr int N = Model::kDof;
  using Measurement = JointMeasurement<T, N>;
  using Evaluation = MotorPdEvaluation<T, N>;
  using Gains = MotorPdGains<T, N>;

  MotorPdGravityController(const Model& model, const DesiredTrajectory<T, N>& trajectory,
                           const Gains& gains, T period_s)
      : model_(model), trajectory_(trajectory), gains_(gains), period_s_(period_s) {
    config_ = first_error({check_finite_positive(period_s, "control.period_s"), check_model(model),
                           trajectory.validate(), gains.validate()});
    if (config_.ok()) {
      alpha_ = gains.gravity_gradient_bound_Nm_per_rad;
      if constexpr (requires { gravity_gradient_bound(model); })
        alpha_ = std::max(alpha_, gravity_gradient_bound(model));
      if (!tomei_condition_holds<T, N>(gains.Kp, model.stiffness_Nm_per_rad, alpha_))
        config_ = {ConfigError::kOutOfRange, "gains.Kp"};
    }
  }

  ConfigStatus config_status() const { return config_; }
  void restart() { last_ = {}; }

  Evaluation evaluate(const Measurement& y, T t_s) const {
    Evaluation e;
    e.desired = trajectory_.sample(t_s);
    e.gravity_Nm = model_.gravity(e.desired.q_rad);
    e.qm_star_rad = e.desired.q_rad + e.gravity_Nm.cwiseQuotient(model_.stiffness_Nm_per_rad);
    e.tau_Nm = -gains_.Kp * (y.qm_rad - e.qm_star_rad) - gains_.Kd * y.dqm_rad_s + e.gravity_Nm;
    return e;
  }

  TorqueCommand<T, N> step(const Measurement& y, T t_s) {
    return checked_step(
        config_, y, t_s, [this](const Measurement& m, T t) { return evaluate(m, t); }, last_);
  }

  // alpha used in Tomei's condition [N m/rad].
  T gravity_gradient_bound_Nm_per_rad() const { return alpha_; }
  const Evaluation& last() const { return last_; }
  const KStatus<T>& k_status() const { return k_status_; }
  const Model& model() const { return model_; }
  const Gains& gains() const { return gains_; }
  T period_s() const { return period_s_; }

 private:
  Model model_;
  DesiredTrajectory<T, N> trajectory_;
  Gains gains_;
  T period_s_;
  T alpha_ = T(0);
  ConfigStatus config_{};
  KStatus<T> k_status_{};
  Evaluation last_{};
};

}  // namespace fj
