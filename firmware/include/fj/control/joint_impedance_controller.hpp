#pragma once
// Joint impedance for elastic joints (Albu-Schaeffer, Ott & Hirzinger, IJRR 2007): per joint a
// link-side stiffness K_q and a motor-side damping D about a desired position (or a slow
// trajectory) q_d, passive for any K_q in [0, K):
//   theta_d = q_d + K^-1 g(q_d)                   the motor angles that hold q_d at rest
//   K_theta = K_q K / (K - K_q)                   in series with the spring K: K_q at the link
//   u       = -K_theta (theta - theta_d) - D (theta' - q_d') + g(q_bar(theta)) + w + v
//   tau     = rho u + (1 - rho) K (theta - q)     torque feedback: motor inertia shaped to J / rho
// g(q_bar(theta)) is the gravity at the static link position for motor angles theta
// (fj/interaction/static_link_position.hpp), so u uses the motor angles only besides the spring
// torque. With the motor dynamics J theta'' + K (theta - q) = tau this gives
// (J / rho) theta'' + K (theta - q) = u, and for constant q_d and no external torque the storage
//   S = 1/2 q'^T M q' + 1/2 theta'^T (J / rho) theta' + 1/2 (theta - q)^T K (theta - q) + V_g(q)
//       + 1/2 (theta - theta_d)^T K_theta (theta - theta_d) - V_gbar(theta),
//   V_gbar(theta) = V_g(q_bar) + 1/2 g(q_bar)^T K^-1 g(q_bar)   (dV_gbar/dtheta = g(q_bar))
// has S' = -theta'^T D theta' <= 0 (with the guards w + v, fj/interaction/joint_guard.hpp: S gains
// their wall potential W(theta) and S' only loses their dampers' power) (docs/interaction.md; storage_J() evaluates it). The link
// stiffness is K_q where the gravity gradient G is small against K; the gap grows with G / K
// (docs/interaction.md has the measured values: within 2.1 % on the iiwa).
// Hand-guiding: K_q = 0 (gravity compensation and damping only) with the guards' walls at the
// joint limits and their velocity limit (docs/interaction.md, Hand-guiding).
// Allocation-free; bounded time (kStaticIterations + 2 gravity evaluations per step).
#include "fj/config_status.hpp"
#include "fj/control/model_based_law.hpp"
#include "fj/interaction/joint_guard.hpp"
#include "fj/interaction/static_link_position.hpp"
#include "fj/math/checks.hpp"
#include "fj/model/flexible_joint_model.hpp"
#include "fj/trajectory/desired_trajectory.hpp"

namespace fj {

template <class T, int N>
struct JointImpedanceGains {
  Vec<T, N> stiffness_Nm_per_rad = Vec<T, N>::Constant(T(100));  // K_q, link side; 0 <= K_q < K
  Vec<T, N> damping_Nms_per_rad = Vec<T, N>::Constant(T(10));     // D, motor side; >= 0
  Vec<T, N> inertia_ratio = Vec<T, N>::Constant(T(1));            // rho = J / J_shaped; >= 1
  JointGuardOptions<T, N> guard{};                                  // walls, velocity limit; default off

  ConfigStatus validate() const {
    if (!all_finite(stiffness_Nm_per_rad) || !(stiffness_Nm_per_rad.array() >= T(0)).all())
      return {ConfigError::kOutOfRange, "gains.stiffness_Nm_per_rad"};
    if (!all_finite(damping_Nms_per_rad) || !(damping_Nms_per_rad.array() >= T(0)).all())
      return {ConfigError::kOutOfRange, "gains.damping_Nms_per_rad"};
    if (!all_finite(inertia_ratio) || !(inertia_ratio.array() >= T(1)).all())
      return {ConfigError::kOutOfRange, "gains.inertia_ratio"};
    return guard.validate();
  }
};

template <class T, int N>
struct JointImpedanceEvaluation {
  TrajectorySample<T, N> desired{};
  Vec<T, N> theta_d_rad = Vec<T, N>::Zero();
  Vec<T, N> gravity_Nm = Vec<T, N>::Zero();  // g(q_bar(theta))
  Vec<T, N> guard_Nm = Vec<T, N>::Zero();    // w + v (joint_guard.hpp)
  Vec<T, N> u_Nm = Vec<T, N>::Zero();
  Vec<T, N> tau_Nm = Vec<T, N>::Zero();
};

template <FlexibleJointModel Model>
class JointImpedanceController
    : public ModelBasedLaw<JointImpedanceController<Model>, Model,
                           JointImpedanceGains<typename Model::Scalar, Model::kDof>,
                           JointImpedanceEvaluation<typename Model::Scalar, Model::kDof>> {
  using Base = ModelBasedLaw<JointImpedanceController<Model>, Model,
                             JointImpedanceGains<typename Model::Scalar, Model::kDof>,
                             JointImpedanceEvaluation<typename Model::Scalar, Model::kDof>>;

 public:
  using typename Base::Evaluation;
  using typename Base::Gains;
  using typename Base::Measurement;
  using typename Base::T;
  using Base::N;

  JointImpedanceController(const Model& model, const DesiredTrajectory<T, N>& trajectory, const Gains& gains,
                           T period_s)
      : Base(model, trajectory, gains, period_s) {
    if (config_.ok() && !(gains.stiffness_Nm_per_rad.array() < model.stiffness_Nm_per_rad.array()).all())
      config_ = {ConfigError::kOutOfRange, "gains.stiffness_Nm_per_rad (must be below the joint's K)"};
    const Vec<T, N>& K = model.stiffness_Nm_per_rad;
    motor_stiffness_ = gains.stiffness_Nm_per_rad.cwiseProduct(K).cwiseQuotient(K - gains.stiffness_Nm_per_rad);
  }

  Evaluation evaluate(const Measurement& y, const RunTime<T>& t) const {
    Evaluation e;
    e.desired = trajectory_.sample(t);
    const Vec<T, N>& K = model_.stiffness_Nm_per_rad;
    e.theta_d_rad = e.desired.q_rad + model_.gravity(e.desired.q_rad).cwiseQuotient(K);
    e.gravity_Nm = motor_side_gravity_Nm(model_, y.qm_rad);
    e.guard_Nm = joint_guard_torque_Nm(gains_.guard, y.qm_rad, y.dqm_rad_s);
    e.u_Nm = -motor_stiffness_.cwiseProduct(y.qm_rad - e.theta_d_rad) -
             gains_.damping_Nms_per_rad.cwiseProduct(y.dqm_rad_s - e.desired.dq_rad_s) + e.gravity_Nm +
             e.guard_Nm;
    const Vec<T, N> tau_J = K.cwiseProduct(y.qm_rad - y.ql_rad);
    e.tau_Nm = gains_.inertia_ratio.cwiseProduct(e.u_Nm) +
               (Vec<T, N>::Ones() - gains_.inertia_ratio).cwiseProduct(tau_J);
    e.tau_Nm += this->friction_feedforward_Nm(e.desired.dq_rad_s);
    return e;
  }

  // K_theta [N m/rad].
  const Vec<T, N>& motor_stiffness_Nm_per_rad() const { return motor_stiffness_; }

  // S of the header (with the guards' W) for the state (q, q', theta, theta') and a constant q_d [J], on the law's
  // model; q_bar converged with `iterations` static iterations.
  T storage_J(const Vec<T, N>& q, const Vec<T, N>& dq, const Vec<T, N>& theta, const Vec<T, N>& dtheta,
              const Vec<T, N>& q_d, int iterations = 20) const {
    const Vec<T, N>& K = model_.stiffness_Nm_per_rad;
    const Vec<T, N> theta_d = q_d + model_.gravity(q_d).cwiseQuotient(K);
    const Vec<T, N> q_bar = static_link_position(model_, theta, iterations);
    const Vec<T, N> g_bar = model_.gravity(q_bar);
    const Vec<T, N> spring = theta - q, offset = theta - theta_d;
    const T kinetic = T(0.5) * dq.dot(model_.inertia(q) * dq) +
                      T(0.5) * dtheta.dot(model_.motor_inertia_kgm2.cwiseQuotient(gains_.inertia_ratio).cwiseProduct(dtheta));
    const T potential = T(0.5) * spring.dot(K.cwiseProduct(spring)) + model_.potential_energy_J(q) +
                        T(0.5) * offset.dot(motor_stiffness_.cwiseProduct(offset)) -
                        (model_.potential_energy_J(q_bar) + T(0.5) * g_bar.dot(g_bar.cwiseQuotient(K))) +
                        joint_guard_potential_J(gains_.guard, theta);
    return kinetic + potential;
  }

 private:
  using Base::config_;
  using Base::gains_;
  using Base::model_;
  using Base::trajectory_;
  Vec<T, N> motor_stiffness_ = Vec<T, N>::Zero();
};

}  // namespace fj
