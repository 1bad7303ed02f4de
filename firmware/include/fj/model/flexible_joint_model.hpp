#pragma once
// The flexible-joint arm model of the paper, equations (1)-(2):
//   M(q_l) q_l'' + C(q_l, q_l') q_l' + G(q_l) = K (q_m - q_l)     (links)
//   J q_m'' + K (q_m - q_l) = tau                                 (motors)
// with J and K diagonal (stored as vectors), and the rigid-body part linear in theta (P3):
//   M(q) a + C(q, dq) v + G(q) = Y(q, dq, v, a) theta.
// A model is a plain value type; `regressor` is a template on the scalar so that it can be
// evaluated on jets (exact time derivatives) as well as on the model's own scalar. It is called
// on the model (a serial chain's regressor depends on its kinematics).
#include <concepts>

#include "fj/math/types.hpp"

namespace fj {

template <class M>
concept FlexibleJointModel = requires(const M m, const Vec<typename M::Scalar, M::kDof> q) {
  typename M::Scalar;
  requires M::kDof >= 1;
  requires M::kParams >= 1;
  { m.theta } -> std::convertible_to<Vec<typename M::Scalar, M::kParams>>;
  { m.motor_inertia_kgm2 } -> std::convertible_to<Vec<typename M::Scalar, M::kDof>>;
  { m.stiffness_Nm_per_rad } -> std::convertible_to<Vec<typename M::Scalar, M::kDof>>;
  { m.inertia(q) } -> std::convertible_to<SquareMat<typename M::Scalar, M::kDof>>;
  { m.coriolis(q, q) } -> std::convertible_to<SquareMat<typename M::Scalar, M::kDof>>;
  { m.gravity(q) } -> std::convertible_to<Vec<typename M::Scalar, M::kDof>>;
  { m.potential_energy_J(q) } -> std::convertible_to<typename M::Scalar>;
  { m.regressor(q, q, q, q) } -> std::convertible_to<Mat<typename M::Scalar, M::kDof, M::kParams>>;
};

// C(q, dq) dq + G(q): the model's own `bias` when it has one (a serial chain: one Newton-Euler
// pass instead of forming C column by column), else by C and G.
template <FlexibleJointModel M>
Vec<typename M::Scalar, M::kDof> bias_force(const M& model, const Vec<typename M::Scalar, M::kDof>& q,
                                           const Vec<typename M::Scalar, M::kDof>& dq) {
  if constexpr (requires { model.bias(q, dq); }) {
    return model.bias(q, dq);
  } else {
    return model.coriolis(q, dq) * dq + model.gravity(q);
  }
}

// W_l of the paper's (6): M(q) a + C(q, dq) v - G(q) = W_l theta. Since C(q, dq) 0 = 0 and
// M(q) 0 = 0, Y(q, dq, 0, 0) theta = G(q), hence W_l = Y(q, dq, v, a) - 2 Y(q, dq, 0, 0).
template <FlexibleJointModel M>
Mat<typename M::Scalar, M::kDof, M::kParams> link_regressor_minus_gravity(
    const M& model, const Vec<typename M::Scalar, M::kDof>& q, const Vec<typename M::Scalar, M::kDof>& dq,
    const Vec<typename M::Scalar, M::kDof>& v, const Vec<typename M::Scalar, M::kDof>& a) {
  using T = typename M::Scalar;
  const Vec<T, M::kDof> zero = Vec<T, M::kDof>::Zero();
  return model.regressor(q, dq, v, a) - T(2) * model.regressor(q, dq, zero, zero);
}

}  // namespace fj
