#pragma once
// The Lyapunov functions of Theorems 1 and 2, evaluated with the TRUE plant parameters. This is
// analysis, not control: it needs theta, J and K, which the adaptive law does not know.
//   V1 = s_l'M s_l/2 + s_m'J s_m/2 + k^2/2
//   V2 = s_l'M s_l/2 + s_m^'J s_m^/2 + th~'G_th^-1 th~/2 + J~'G_J^-1 J~/2 + K~'G_K^-1 K~/2 + k^2/2
// and their claimed rate  -s_l'K_l s_l - s_m'K_m s_m  (with s_m^ for Theorem 2).
#include "fj/control/adaptive_controller.hpp"
#include "fj/control/nonadaptive_controller.hpp"

namespace fj::sim {

template <FlexibleJointModel Model>
typename Model::Scalar lyapunov_v1(const Model& truth, const Vec<typename Model::Scalar, Model::kDof>& ql,
                                   const Vec<typename Model::Scalar, Model::kDof>& s_l,
                                   const Vec<typename Model::Scalar, Model::kDof>& s_m,
                                   typename Model::Scalar k) {
  using T = typename Model::Scalar;
  return T(0.5) * s_l.dot(truth.inertia(ql) * s_l) +
         T(0.5) * s_m.dot(truth.motor_inertia_kgm2.cwiseProduct(s_m)) + T(0.5) * k * k;
}

template <FlexibleJointModel Model>
typename Model::Scalar lyapunov_v2(
    const Model& truth, const Vec<typename Model::Scalar, Model::kDof>& ql,
    const Vec<typename Model::Scalar, Model::kDof>& s_l,
    const Vec<typename Model::Scalar, Model::kDof>& s_m_hat, typename Model::Scalar k,
    const InitialEstimates<typename Model::Scalar, Model::kDof, Model::kParams>& est,
    const AdaptationGains<typename Model::Scalar, Model::kDof, Model::kParams>& gains) {
  using T = typename Model::Scalar;
  const auto th = est.theta_hat - truth.theta;
  const auto dj = est.J_hat - truth.motor_inertia_kgm2;
  const auto dk = est.K_hat - truth.stiffness_Nm_per_rad;
  return lyapunov_v1(truth, ql, s_l, s_m_hat, k) +
         T(0.5) * th.dot(gains.Gamma_theta.ldlt().solve(th)) +
         T(0.5) * dj.dot(gains.Gamma_J.ldlt().solve(dj)) +
         T(0.5) * dk.dot(gains.Gamma_K.ldlt().solve(dk));
}

template <class T, int N>
T claimed_rate(const SquareMat<T, N>& K_l, const SquareMat<T, N>& K_m, const Vec<T, N>& s_l,
               const Vec<T, N>& s_m) {
  return -s_l.dot(K_l * s_l) - s_m.dot(K_m * s_m);
}

}  // namespace fj::sim
