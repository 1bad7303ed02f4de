#pragma once
// The link acceleration and jerk of the flexible-joint model, computed from measured positions
// and velocities only (docs/derivation_baselines.md, section 5.1). With n = C(q, q') q' + G(q),
// q = q_l and the link equation M q'' + n = K (q_m - q):
//   q''  = M^-1 (K (q_m - q) - n)
//   q''' = M^-1 (K (q_m' - q') - M' q'' - n')
//   h    = M'' q'' + 2 M' q''' + n''    so that   M q'''' + h = K (q_m'' - q'')
// M', M'', n', n'' are the exact time derivatives along the motion, by running the model's
// regressor R(q, dq, v, a) = M(q) a + C(q, dq) v + G(q) = Y theta on jets:
//   pass 1 (first order):  q -> (q, q'),        dq = v -> (q', q''),         a -> (q'', 0)
//       coefficient 1 = M' q'' + n'
//   pass 2 (second order): q -> (q, q', q''/2), dq = v -> (q', q'', q'''/2), a -> (q'', q''', 0)
//       2 * coefficient 2 = M'' q'' + 2 M' q''' + n''
// (seeding a's second coefficient with 0 removes the M q'''' term). No finite differences.
#include <Eigen/Cholesky>

#include "fj/control/measurement.hpp"
#include "fj/math/jet.hpp"
#include "fj/model/flexible_joint_model.hpp"

namespace fj {

template <class T, int N>
struct LinkMotion {
  SquareMat<T, N> inertia = SquareMat<T, N>::Identity();  // M(q_l)
  Vec<T, N> ddq_rad_s2 = Vec<T, N>::Zero();               // q_l''
  Vec<T, N> d3q_rad_s3 = Vec<T, N>::Zero();               // q_l'''
  Vec<T, N> h_Nm_per_s2 = Vec<T, N>::Zero();              // M'' q'' + 2 M' q''' + n''
};

namespace detail {

// Y(q, dq, v, a) theta on jets, row by row (Eigen does not mix jet and plain scalars). A model
// with its own `dynamics` (a serial chain: one Newton-Euler pass, O(N)) evaluates
// M a + C v + g directly instead of forming the N x 10N regressor first.
template <FlexibleJointModel Model, class J>
Vec<J, Model::kDof> regressor_times_theta(const Model& model, const Vec<J, Model::kDof>& q,
                                          const Vec<J, Model::kDof>& dq,
                                          const Vec<J, Model::kDof>& v,
                                          const Vec<J, Model::kDof>& a) {
  if constexpr (requires { model.template dynamics<J>(q, dq, v, a, true); }) {
    return model.template dynamics<J>(q, dq, v, a, true);
  } else {
    const Mat<J, Model::kDof, Model::kParams> y = model.template regressor<J>(q, dq, v, a);
    Vec<J, Model::kDof> out;
    for (int i = 0; i < Model::kDof; ++i) {
      J acc(typename Model::Scalar(0));
      for (int j = 0; j < Model::kParams; ++j) acc += y(i, j) * J(model.theta(j));
      out(i) = acc;
    }
    return out;
  }
}

template <FlexibleJointModel Model, class J>
Vec<J, Model::kDof> regressor_times_theta(const Model& model, const Vec<J, Model::kDof>& q,
                                          const Vec<J, Model::kDof>& dq,
                                          const Vec<J, Model::kDof>& a) {
  return regressor_times_theta(model, q, dq, dq, a);
}

}  // namespace detail

// q_l'' and q_l''' only (pass 1), for the laws that need no h (passivity-based); h stays zero.
template <FlexibleJointModel Model>
LinkMotion<typename Model::Scalar, Model::kDof> link_acceleration_and_jerk(
    const Model& model, const JointMeasurement<typename Model::Scalar, Model::kDof>& y) {
  using T = typename Model::Scalar;
  constexpr int N = Model::kDof;
  LinkMotion<T, N> out;
  const Vec<T, N>& K = model.stiffness_Nm_per_rad;
  out.inertia = model.inertia(y.ql_rad);
  const Eigen::LLT<SquareMat<T, N>> llt(out.inertia);
  const Vec<T, N> n = bias_force(model, y.ql_rad, y.dql_rad_s);
  out.ddq_rad_s2 = llt.solve(K.cwiseProduct(y.qm_rad - y.ql_rad) - n);

  using J1 = Jet<T, 1>;
  Vec<J1, N> q1, dq1, a1;
  for (int i = 0; i < N; ++i) {
    q1(i).c = {y.ql_rad(i), y.dql_rad_s(i)};
    dq1(i).c = {y.dql_rad_s(i), out.ddq_rad_s2(i)};
    a1(i).c = {out.ddq_rad_s2(i), T(0)};
  }
  const Vec<J1, N> r1 = detail::regressor_times_theta(model, q1, dq1, a1);
  Vec<T, N> dM_a_plus_dn;
  for (int i = 0; i < N; ++i) dM_a_plus_dn(i) = r1(i).c[1];
  out.d3q_rad_s3 = llt.solve(K.cwiseProduct(y.dqm_rad_s - y.dql_rad_s) - dM_a_plus_dn);
  return out;
}

template <FlexibleJointModel Model>
LinkMotion<typename Model::Scalar, Model::kDof> link_motion(
    const Model& model, const JointMeasurement<typename Model::Scalar, Model::kDof>& y) {
  using T = typename Model::Scalar;
  constexpr int N = Model::kDof;
  LinkMotion<T, N> out = link_acceleration_and_jerk(model, y);
  using J2 = Jet<T, 2>;
  Vec<J2, N> q2, dq2, a2;
  for (int i = 0; i < N; ++i) {
    q2(i) = J2::from_derivatives(y.ql_rad(i), y.dql_rad_s(i), out.ddq_rad_s2(i));
    dq2(i) = J2::from_derivatives(y.dql_rad_s(i), out.ddq_rad_s2(i), out.d3q_rad_s3(i));
    a2(i).c = {out.ddq_rad_s2(i), out.d3q_rad_s3(i), T(0)};
  }
  const Vec<J2, N> r2 = detail::regressor_times_theta(model, q2, dq2, a2);
  for (int i = 0; i < N; ++i) out.h_Nm_per_s2(i) = T(2) * r2(i).c[2];
  return out;
}

}  // namespace fj
