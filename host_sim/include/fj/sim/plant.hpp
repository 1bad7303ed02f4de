#pragma once
// The flexible-joint arm as a 4n-state ODE, equations (1)-(2) plus optional joint friction and
// an external joint torque tau_ext on the link side (a contact; default zero):
//   M(q_l) q_l'' = K (q_m - q_l) - C(q_l, q_l') q_l' - G(q_l) - D_l q_l' - f_l(q_l') + tau_ext
//   J q_m''      = tau - K (q_m - q_l) - D_m q_m' - f_m(q_m')
// f_l, f_m: Coulomb + Stribeck with the sign regularised by tanh (fj/model/joint_friction.hpp,
// which states the creep velocity it allows and the RK4 step it needs); default none.
// integrated with classic fixed-step RK4, tau held constant over the step (zero-order hold, as a
// drive applies a command until the next one). Optional per-joint torque limit (saturation).
// Host-side: double precision; nothing here runs on the target.
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "fj/model/flexible_joint_model.hpp"
#include "fj/model/joint_friction.hpp"

namespace fj::sim {

template <class T, int N>
struct PlantState {
  Vec<T, N> ql_rad = Vec<T, N>::Zero();
  Vec<T, N> dql_rad_s = Vec<T, N>::Zero();
  Vec<T, N> qm_rad = Vec<T, N>::Zero();
  Vec<T, N> dqm_rad_s = Vec<T, N>::Zero();

  PlantState operator+(const PlantState& o) const {
    return {ql_rad + o.ql_rad, dql_rad_s + o.dql_rad_s, qm_rad + o.qm_rad, dqm_rad_s + o.dqm_rad_s};
  }
  PlantState operator*(T h) const { return {ql_rad * h, dql_rad_s * h, qm_rad * h, dqm_rad_s * h}; }
  bool finite() const {
    return ql_rad.allFinite() && dql_rad_s.allFinite() && qm_rad.allFinite() &&
           dqm_rad_s.allFinite();
  }
};

template <class T, int N>
struct PlantOptions {
  Vec<T, N> link_viscous_Nms_per_rad = Vec<T, N>::Zero();
  Vec<T, N> motor_viscous_Nms_per_rad = Vec<T, N>::Zero();
  Vec<T, N> torque_limit_Nm = Vec<T, N>::Constant(std::numeric_limits<T>::infinity());
  // Coulomb and Stribeck friction on each side (their own viscous term adds to the above).
  JointFriction<T, N> motor_friction{};
  JointFriction<T, N> link_friction{};
};

template <FlexibleJointModel Model>
class Plant {
 public:
  using T = typename Model::Scalar;
  static constexpr int N = Model::kDof;
  using State = PlantState<T, N>;
  using Vector = Vec<T, N>;

  Plant(const Model& model, const PlantOptions<T, N>& options)
      : model_(model), opt_(options), motor_friction_(options.motor_friction.any()),
        link_friction_(options.link_friction.any()) {}

  const Model& model() const { return model_; }
  const PlantOptions<T, N>& options() const { return opt_; }

  Vector saturate(const Vector& tau_Nm) const {
    return tau_Nm.cwiseMax(-opt_.torque_limit_Nm).cwiseMin(opt_.torque_limit_Nm);
  }

  // x' for an applied (already saturated) torque and an external link-side torque.
  State derivative(const State& x, const Vector& tau_Nm) const { return derivative(x, tau_Nm, Vector::Zero()); }
  State derivative(const State& x, const Vector& tau_Nm, const Vector& external_Nm) const {
    const Vector spring_Nm = model_.stiffness_Nm_per_rad.cwiseProduct(x.qm_rad - x.ql_rad);
    Vector link_rhs = minus_bias(spring_Nm + external_Nm, x.ql_rad, x.dql_rad_s) -
                      opt_.link_viscous_Nms_per_rad.cwiseProduct(x.dql_rad_s);
    if (link_friction_) link_rhs -= opt_.link_friction.torque_Nm(x.dql_rad_s);
    Vector motor_rhs = tau_Nm - spring_Nm - opt_.motor_viscous_Nms_per_rad.cwiseProduct(x.dqm_rad_s);
    if (motor_friction_) motor_rhs -= opt_.motor_friction.torque_Nm(x.dqm_rad_s);
    State d;
    d.ql_rad = x.dql_rad_s;
    d.dql_rad_s = model_.inertia(x.ql_rad).llt().solve(link_rhs);
    d.qm_rad = x.dqm_rad_s;
    d.dqm_rad_s = motor_rhs.cwiseQuotient(model_.motor_inertia_kgm2);
    return d;
  }

  // One RK4 step of length h_s with tau (and tau_ext, not saturated) held.
  State step(const State& x, const Vector& tau_Nm, T h_s) const { return step(x, tau_Nm, h_s, Vector::Zero()); }
  State step(const State& x, const Vector& tau_Nm, T h_s, const Vector& external_Nm) const {
    const Vector u = saturate(tau_Nm);
    const State k1 = derivative(x, u, external_Nm);
    const State k2 = derivative(x + k1 * (h_s / 2), u, external_Nm);
    const State k3 = derivative(x + k2 * (h_s / 2), u, external_Nm);
    const State k4 = derivative(x + k3 * h_s, u, external_Nm);
    return x + (k1 + k2 * T(2) + k3 * T(2) + k4) * (h_s / 6);
  }

  // The power the friction and viscous terms take out of the arm at x [W] (>= 0: they only
  // dissipate; energy_J' = q_m' tau - this).
  T friction_power_W(const State& x) const {
    T p = x.dql_rad_s.dot(opt_.link_viscous_Nms_per_rad.cwiseProduct(x.dql_rad_s)) +
          x.dqm_rad_s.dot(opt_.motor_viscous_Nms_per_rad.cwiseProduct(x.dqm_rad_s));
    if (link_friction_) p += x.dql_rad_s.dot(opt_.link_friction.torque_Nm(x.dql_rad_s));
    if (motor_friction_) p += x.dqm_rad_s.dot(opt_.motor_friction.torque_Nm(x.dqm_rad_s));
    return p;
  }

  // Total mechanical energy [J]: link and rotor kinetic energy, spring and gravity potential.
  T energy_J(const State& x) const {
    const Vector defl = x.qm_rad - x.ql_rad;
    return T(0.5) * x.dql_rad_s.dot(model_.inertia(x.ql_rad) * x.dql_rad_s) +
           T(0.5) * x.dqm_rad_s.dot(model_.motor_inertia_kgm2.cwiseProduct(x.dqm_rad_s)) +
           T(0.5) * defl.dot(model_.stiffness_Nm_per_rad.cwiseProduct(defl)) +
           model_.potential_energy_J(x.ql_rad);
  }

  // Static equilibrium of the motors for links held at q_l: K (q_m - q_l) = G(q_l).
  Vector static_motor_position(const Vector& ql_rad) const {
    return ql_rad + model_.gravity(ql_rad).cwiseQuotient(model_.stiffness_Nm_per_rad);
  }

 private:
  // f - C(q, dq) dq - G(q): with one Newton-Euler pass where the model has one (a serial
  // chain); the hand-written models keep their original order of operations.
  Vector minus_bias(const Vector& f, const Vector& q, const Vector& dq) const {
    if constexpr (requires { model_.bias(q, dq); }) {
      return f - model_.bias(q, dq);
    } else {
      return f - model_.coriolis(q, dq) * dq - model_.gravity(q);
    }
  }

  Model model_;
  PlantOptions<T, N> opt_;
  bool motor_friction_ = false;  // any Coulomb / Stribeck term: without, the frictionless
  bool link_friction_ = false;   // plant's arithmetic, unchanged
};

}  // namespace fj::sim
