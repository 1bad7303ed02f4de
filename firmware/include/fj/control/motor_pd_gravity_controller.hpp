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
#include "fj/control/model_based_law.hpp"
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
class MotorPdGravityController
    : public ModelBasedLaw<MotorPdGravityController<Model>, Model,
                           MotorPdGains<typename Model::Scalar, Model::kDof>,
                           MotorPdEvaluation<typename Model::Scalar, Model::kDof>> {
  using Base = ModelBasedLaw<MotorPdGravityController<Model>, Model,
                             MotorPdGains<typename Model::Scalar, Model::kDof>,
                             MotorPdEvaluation<typename Model::Scalar, Model::kDof>>;

 public:
  using typename Base::Evaluation;
  using typename Base::Gains;
  using typename Base::Measurement;
  using typename Base::T;
  using Base::N;

  MotorPdGravityController(const Model& model, const DesiredTrajectory<T, N>& trajectory,
                           const Gains& gains, T period_s)
      : Base(model, trajectory, gains, period_s) {
    if (config_.ok()) {
      alpha_ = gains.gravity_gradient_bound_Nm_per_rad;
      if constexpr (requires { gravity_gradient_bound(model); })
        alpha_ = std::max(alpha_, gravity_gradient_bound(model));
      if (!tomei_condition_holds<T, N>(gains.Kp, model.stiffness_Nm_per_rad, alpha_))
        config_ = {ConfigError::kOutOfRange, "gains.Kp"};
    }
  }

  Evaluation evaluate(const Measurement& y, const RunTime<T>& t) const {
    Evaluation e;
    e.desired = trajectory_.sample(t);
    e.gravity_Nm = model_.gravity(e.desired.q_rad);
    e.qm_star_rad = e.desired.q_rad + e.gravity_Nm.cwiseQuotient(model_.stiffness_Nm_per_rad);
    e.tau_Nm = -gains_.Kp * (y.qm_rad - e.qm_star_rad) - gains_.Kd * y.dqm_rad_s + e.gravity_Nm;
    // Motor friction feed-forward (set_friction_compensation) at the nominal motor velocity: this
    // law has no motor reference velocity, so the desired link velocity's (q_m ~ q_l).
    e.tau_Nm += this->friction_feedforward_Nm(e.desired.dq_rad_s);
    return e;
  }

  // alpha used in Tomei's condition [N m/rad].
  T gravity_gradient_bound_Nm_per_rad() const { return alpha_; }

 private:
  using Base::config_;
  using Base::gains_;
  using Base::model_;
  using Base::trajectory_;
  T alpha_ = T(0);
};

}  // namespace fj
