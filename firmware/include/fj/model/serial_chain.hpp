#pragma once
// A serial chain of N rigid links joined by revolute or prismatic joints, each link driven
// through an elastic joint (the paper's model, equations (1)-(2), for any serial arm):
//   M(q) q'' + C(q, q') q' + g(q) = K (q_m - q),   J q_m'' + K (q_m - q) = tau.
//
// Kinematics: joint i's frame sits at (origin_R, origin_p) in link i-1's frame at q_i = 0 and
// moves about (revolute) or along (prismatic) `axis`, a unit vector in that frame; link i's
// frame is the moved joint frame (URDF's convention). Link 0's parent is the fixed base, in
// whose frame `gravity_m_s2` is given.
//
// Parameters: theta stacks the ten inertial parameters of each link in its own frame
// (fj/model/spatial.hpp: m, m c, rotational inertia about the link origin), so the rigid-body
// dynamics are linear in theta: M a + C(q, q') v + g = Y(q, q', v, a) theta, kParams = 10 N.
// These are the full (not the base) parameters: adaptive laws may use them as they are; the
// identifiable combinations are computed on the host (host_sim/include/fj/sim/base_parameters.hpp).
//
// C is the Christoffel-consistent factorisation (C_ij = sum_k Gamma_ijk q'_k, so M' - 2C is
// skew), by the body-level factorisation of Echeandia & Wensing (2021, ASME J. Computational
// and Nonlinear Dynamics 16(9), "Numerical methods to compute the Coriolis matrix and
// Christoffel symbols for rigid-body systems"), written here in body coordinates:
//   f_i = I_i alpha_i + 1/2 [ v_i x* (I_i w_i) + I_i (v_i x w_i) + w_i x* (I_i v_i) ]
// with v_i the body velocity from q', w_i from v, and alpha_i = J_i a + J_i' v, propagated as
//   v_i = X_i v_{i-1} + S_i q'_i,  w_i = X_i w_{i-1} + S_i v_i,
//   alpha_i = X_i alpha_{i-1} + S_i a_i + w_i x (S_i q'_i),  alpha_base = -gravity.
// With v = q' this is the recursive Newton-Euler algorithm. tests/unit/serial_chain_test.cpp
// checks C against Christoffel symbols of M computed on jets.
//
// Everything is fixed-size, allocation-free and exception-free; `regressor` and `dynamics` are
// templates on the scalar so that they run on jets (desired-regressor derivatives).
#include <array>
#include <cmath>
#include <cstdint>

#include "fj/config_status.hpp"
#include "fj/math/checks.hpp"
#include "fj/math/sin_cos.hpp"
#include "fj/model/spatial.hpp"

namespace fj {

enum class JointKind : std::uint8_t { kRevolute = 0, kPrismatic = 1 };

template <class T>
struct ChainJoint {
  JointKind kind = JointKind::kRevolute;
  spatial::Mat3<T> origin_R = spatial::Mat3<T>::Identity();  // joint frame axes in the parent link frame
  spatial::Vec3<T> origin_p_m = spatial::Vec3<T>::Zero();    // joint frame origin in the parent link frame
  spatial::Vec3<T> axis = spatial::Vec3<T>(T(0), T(0), T(1));  // unit, in the joint frame
};

template <class T, int N>
struct SerialChain {
  static_assert(N >= 1 && N <= 7, "serial chains of 1 to 7 joints");
  using Scalar = T;
  static constexpr int kDof = N;
  static constexpr int kParams = spatial::kBodyParams * N;
  using Vector = Vec<T, N>;
  using Matrix = SquareMat<T, N>;

  std::array<ChainJoint<T>, N> joints{};
  spatial::Vec3<T> gravity_m_s2 = spatial::Vec3<T>(T(0), T(0), T(-9.81));  // in the base frame
  Vec<T, kParams> theta = Vec<T, kParams>::Zero();
  Vector motor_inertia_kgm2 = Vector::Ones();
  Vector stiffness_Nm_per_rad = Vector::Ones();

  // The ten parameters of link i (a view into theta).
  auto link_params(int i) const { return theta.template segment<spatial::kBodyParams>(spatial::kBodyParams * i); }
  auto link_params(int i) { return theta.template segment<spatial::kBodyParams>(spatial::kBodyParams * i); }

  // Link i's parameters from its mass, centre of mass and inertia about the centre of mass,
  // all in link i's frame.
  void set_link_inertial(int i, T mass_kg, const spatial::Vec3<T>& com_m, const spatial::Mat3<T>& inertia_com_kgm2) {
    const spatial::Mat3<T> I_o =
        inertia_com_kgm2 + mass_kg * (com_m.squaredNorm() * spatial::Mat3<T>::Identity() - com_m * com_m.transpose());
    auto p = link_params(i);
    p(0) = mass_kg;
    p.template segment<3>(1) = mass_kg * com_m;
    p(4) = I_o(0, 0);
    p(5) = I_o(0, 1);
    p(6) = I_o(0, 2);
    p(7) = I_o(1, 1);
    p(8) = I_o(1, 2);
    p(9) = I_o(2, 2);
  }

  ConfigStatus validate() const {
    for (int i = 0; i < N; ++i) {
      const ChainJoint<T>& j = joints[static_cast<std::size_t>(i)];
      using std::abs;
      if (!check_finite(j.origin_R, "robot.joint.origin").ok() || !check_finite(j.origin_p_m, "robot.joint.origin").ok() ||
          !check_finite(j.axis, "robot.joint.axis").ok())
        return {ConfigError::kNonFinite, "robot.joint"};
      if (abs(j.axis.norm() - T(1)) > T(1e-4)) return {ConfigError::kOutOfRange, "robot.joint.axis (not a unit vector)"};
      if (!(j.origin_R.transpose() * j.origin_R).isIdentity(T(1e-4)))
        return {ConfigError::kOutOfRange, "robot.joint.origin (not a rotation)"};
      if (!(link_params(i)(0) > T(0)) || !std::isfinite(link_params(i)(0)))
        return {ConfigError::kNotPositive, "robot.link.mass_kg"};
    }
    return first_error({check_finite(theta, "robot.theta"), check_finite(gravity_m_s2, "robot.gravity_m_s2"),
                        check_all_positive(motor_inertia_kgm2, "model.motor_inertia_kgm2"),
                        check_all_positive(stiffness_Nm_per_rad, "model.stiffness_Nm_per_rad")});
  }

  // ---- kinematics on any scalar ----

  // The transform from link i-1 to link i at joint position qi. The joint's constants stay in T
  // (a constant times a jet is half a jet product).
  template <class S>
  spatial::Transform<S> joint_transform(int i, const S& qi) const {
    const ChainJoint<T>& j = joints[static_cast<std::size_t>(i)];
    const spatial::Vec3<T>& u = j.axis;
    spatial::Transform<S> x;
    for (int r = 0; r < 3; ++r) x.p(r) = S(j.origin_p_m(r));
    if (j.kind == JointKind::kRevolute) {
      const SinCos<S> sc = sin_cos(qi);
      const S& c = sc.cos;
      const S& s = sc.sin;
      const S one_c = T(1) - c;
      spatial::Mat3<S> rot;
      // Rodrigues: c 1 + s u~ + (1 - c) u u^T.
      rot << c + one_c * (u(0) * u(0)), one_c * (u(0) * u(1)) - s * u(2), one_c * (u(0) * u(2)) + s * u(1),  //
          one_c * (u(1) * u(0)) + s * u(2), c + one_c * (u(1) * u(1)), one_c * (u(1) * u(2)) - s * u(0),       //
          one_c * (u(2) * u(0)) - s * u(1), one_c * (u(2) * u(1)) + s * u(0), c + one_c * (u(2) * u(2));
      x.R = spatial::times(j.origin_R, rot);
    } else {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) x.R(r, c) = S(j.origin_R(r, c));
      }
      const spatial::Vec3<T> axis_in_parent = spatial::times(j.origin_R, u);
      for (int r = 0; r < 3; ++r) x.p(r) += axis_in_parent(r) * qi;
    }
    return x;
  }

  // S_i: joint i's motion subspace in link i's frame.
  template <class S>
  spatial::Vec6<S> motion_subspace(int i) const {
    const ChainJoint<T>& j = joints[static_cast<std::size_t>(i)];
    const spatial::Vec3<S> u = j.axis.template cast<S>();
    const spatial::Vec3<S> z = spatial::Vec3<S>::Zero();
    return j.kind == JointKind::kRevolute ? spatial::stack<S>(u, z) : spatial::stack<S>(z, u);
  }

  // ---- the model concept ----

  Matrix inertia(const Vector& q) const {
    // Composite-rigid-body algorithm (Featherstone 2008, table 6.2) for a chain, with the
    // composite inertias carried as ten parameters (spatial::inertia_to_parent), not 6x6.
    std::array<Vec<T, spatial::kBodyParams>, N> Ic;
    std::array<spatial::Transform<T>, N> X;
    for (int i = 0; i < N; ++i) {
      X[static_cast<std::size_t>(i)] = joint_transform<T>(i, q(i));
      Ic[static_cast<std::size_t>(i)] = link_params(i);
    }
    for (int i = N - 1; i > 0; --i) {
      Ic[static_cast<std::size_t>(i - 1)] +=
          spatial::inertia_to_parent(Ic[static_cast<std::size_t>(i)], X[static_cast<std::size_t>(i)]);
    }
    Matrix m;
    for (int i = 0; i < N; ++i) {
      spatial::Vec6<T> F = spatial::inertia_times<T>(Ic[static_cast<std::size_t>(i)], motion_subspace<T>(i));
      m(i, i) = spatial::dot(motion_subspace<T>(i), F);
      for (int j = i; j > 0; --j) {
        F = X[static_cast<std::size_t>(j)].force_to_parent(F);
        m(j - 1, i) = spatial::dot(motion_subspace<T>(j - 1), F);
        m(i, j - 1) = m(j - 1, i);
      }
    }
    return m;
  }

  // C(q, dq), column by column: C e_k = dynamics(q, dq, e_k, 0) without gravity.
  Matrix coriolis(const Vector& q, const Vector& dq) const {
    Matrix c;
    for (int k = 0; k < N; ++k) c.col(k) = dynamics<T>(q, dq, Vector::Unit(k), Vector::Zero(), false);
    return c;
  }

  Vector gravity(const Vector& q) const {
    return dynamics<T>(q, Vector::Zero(), Vector::Zero(), Vector::Zero(), true);
  }

  // C(q, dq) dq + g(q): one Newton-Euler pass (the plant's bias force).
  Vector bias(const Vector& q, const Vector& dq) const { return dynamics<T>(q, dq, dq, Vector::Zero(), true); }

  // U(q) = -gravity . sum_i (m_i p_i + R_i h_i), positions in the base frame, so g = dU/dq.
  T potential_energy_J(const Vector& q) const {
    spatial::Mat3<T> R = spatial::Mat3<T>::Identity();
    spatial::Vec3<T> p = spatial::Vec3<T>::Zero();
    spatial::Vec3<T> moment = spatial::Vec3<T>::Zero();
    for (int i = 0; i < N; ++i) {
      const spatial::Transform<T> x = joint_transform<T>(i, q(i));
      p += R * x.p;
      R = R * x.R;
      const auto pi = link_params(i);
      moment += pi(0) * p + R * pi.template segment<3>(1);
    }
    return -gravity_m_s2.dot(moment);
  }

  // The outward pass at (q, dq, v, a) with gravity scaled: each body's transform from its
  // parent, and its velocity v_i, the velocity w_i of the v-weighted motion and the
  // acceleration alpha_i, in body coordinates. What regressor_times and
  // regressor_transpose_times need of the point, to be shared by both at one point
  // (forward(), below).
  template <class S>
  struct Motion {
    std::array<spatial::Transform<S>, N> X;
    std::array<spatial::Vec6<S>, N> v, w, alpha;
  };

  // M(q) a + C(q, dq) v + [g(q)], evaluated on any scalar.
  template <class S>
  Vec<S, N> dynamics(const Vec<S, N>& q, const Vec<S, N>& dq, const Vec<S, N>& v, const Vec<S, N>& a,
                     bool with_gravity) const {
    return regressor_times<S>(theta, q, dq, v, a, with_gravity ? T(1) : T(0));
  }

  // Y(q, dq, v, a) p with Y's gravity part scaled by gravity_scale, for any parameter vector p
  // (the dynamics are linear in the inertial parameters): one Newton-Euler pass with p in place
  // of theta, O(N), without forming the N x 10N regressor. gravity_scale is 1 for Y, 0 for
  // M a + C v, -1 for the paper's W_l (M a + C v - g).
  template <class S>
  Vec<S, N> regressor_times(const Vec<T, kParams>& p, const Vec<S, N>& q, const Vec<S, N>& dq,
                            const Vec<S, N>& v, const Vec<S, N>& a, T gravity_scale) const {
    return regressor_times<S>(p, forward<S>(q, dq, v, a, gravity_scale));
  }

  // The same at a point whose forward pass is already done (forward(q, dq, v, a, g)).
  template <class S>
  Vec<S, N> regressor_times(const Vec<T, kParams>& p, const Motion<S>& m) const {
    Vec<S, N> tau;
    spatial::Vec6<S> f = spatial::Vec6<S>::Zero();
    for (int i = N - 1; i >= 0; --i) {
      const std::size_t k = static_cast<std::size_t>(i);
      const auto pi = p.template segment<spatial::kBodyParams>(spatial::kBodyParams * i);
      const spatial::Vec6<S> Iw = spatial::inertia_times<S>(pi, m.w[k]);
      const spatial::Vec6<S> Iv = spatial::inertia_times<S>(pi, m.v[k]);
      const spatial::Vec6<S> Ivxw = spatial::inertia_times<S>(pi, spatial::cross_motion<S>(m.v[k], m.w[k]));
      const spatial::Vec6<S> vxIw = spatial::cross_force<S>(m.v[k], Iw);
      const spatial::Vec6<S> wxIv = spatial::cross_force<S>(m.w[k], Iv);
      const spatial::Vec6<S> Ia = spatial::inertia_times<S>(pi, m.alpha[k]);
      for (int r = 0; r < 6; ++r) f(r) += Ia(r) + T(0.5) * (vxIw(r) + Ivxw(r) + wxIv(r));
      tau(i) = spatial::dot(motion_subspace<T>(i), f);
      f = m.X[k].force_to_parent(f);
    }
    return tau;
  }

  // Y(q, dq, v, a)^T s, gravity scaled as in regressor_times: O(N), the adjoint of that pass.
  // Y's column for parameter c of link i is S_j^T X_{j<-i}^* (f_i's c-th column) for j <= i, so
  // (Y^T s) of link i is d(u_i . f_i)/d pi_i with u_i = sum_{j<=i} X_{i<-j} S_j s_j, propagated
  // outwards as u_i = X_i u_{i-1} + S_i s_i; and u . (v x* f) = -(v x u) . f turns the force
  // cross products of f_i into motion cross products of u_i.
  Vec<T, kParams> regressor_transpose_times(const Vector& q, const Vector& dq, const Vector& v,
                                            const Vector& a, const Vector& s, T gravity_scale) const {
    return regressor_transpose_times(forward<T>(q, dq, v, a, gravity_scale), s);
  }
  Vec<T, kParams> regressor_transpose_times(const Motion<T>& m, const Vector& s) const {
    Vec<T, kParams> out;
    spatial::Vec6<T> u = spatial::Vec6<T>::Zero();
    for (int i = 0; i < N; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      u = m.X[k].motion_to_child(u) + motion_subspace<T>(i) * s(i);
      const spatial::Vec6<T> vxw = spatial::cross_motion<T>(m.v[k], m.w[k]);
      const spatial::Vec6<T> minus_vxu = -spatial::cross_motion<T>(m.v[k], u);
      const spatial::Vec6<T> minus_wxu = -spatial::cross_motion<T>(m.w[k], u);
      const Vec<T, spatial::kBodyParams> sym = spatial::inertia_gradient<T>(m.w[k], minus_vxu) +
                                               spatial::inertia_gradient<T>(vxw, u) +
                                               spatial::inertia_gradient<T>(m.v[k], minus_wxu);
      out.template segment<spatial::kBodyParams>(spatial::kBodyParams * i) =
          spatial::inertia_gradient<T>(m.alpha[k], u) + T(0.5) * sym;
    }
    return out;
  }

  // Y(q, dq, v, a) with M a + C(q, dq) v + g = Y theta (N x 10N, block-upper-triangular).
  template <class S>
  Mat<S, N, kParams> regressor(const Vec<S, N>& q, const Vec<S, N>& dq, const Vec<S, N>& v,
                               const Vec<S, N>& a) const {
    Motion<S> m = forward<S>(q, dq, v, a, T(1));
    Mat<S, N, kParams> y = Mat<S, N, kParams>::Zero();
    for (int i = 0; i < N; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      const spatial::Vec6<S> vxw = spatial::cross_motion<S>(m.v[k], m.w[k]);
      Mat<S, 6, spatial::kBodyParams> U = spatial::inertia_regressor<S>(m.alpha[k]);
      const Mat<S, 6, spatial::kBodyParams> Aw = spatial::inertia_regressor<S>(m.w[k]);
      const Mat<S, 6, spatial::kBodyParams> Av = spatial::inertia_regressor<S>(m.v[k]);
      const Mat<S, 6, spatial::kBodyParams> Avxw = spatial::inertia_regressor<S>(vxw);
      const S half(T(0.5));
      for (int c = 0; c < spatial::kBodyParams; ++c) {
        const spatial::Vec6<S> sym = spatial::cross_force<S>(m.v[k], Aw.col(c)) + Avxw.col(c) +
                                     spatial::cross_force<S>(m.w[k], Av.col(c));
        U.col(c) += half * sym;
      }
      for (int j = i; j >= 0; --j) {
        const spatial::Vec6<S> s = motion_subspace<S>(j);
        for (int c = 0; c < spatial::kBodyParams; ++c) y(j, spatial::kBodyParams * i + c) = s.dot(U.col(c));
        if (j > 0) {
          for (int c = 0; c < spatial::kBodyParams; ++c) U.col(c) = m.X[static_cast<std::size_t>(j)].force_to_parent(U.col(c));
        }
      }
    }
    return y;
  }

  template <class S>
  Motion<S> forward(const Vec<S, N>& q, const Vec<S, N>& dq, const Vec<S, N>& v, const Vec<S, N>& a,
                    T gravity_scale) const {
    Motion<S> m;
    spatial::Vec6<S> v_prev = spatial::Vec6<S>::Zero();
    spatial::Vec6<S> w_prev = spatial::Vec6<S>::Zero();
    spatial::Vec6<S> alpha_prev = spatial::Vec6<S>::Zero();
    if (gravity_scale != T(0)) {
      for (int r = 0; r < 3; ++r) alpha_prev(3 + r) = S(-gravity_scale * gravity_m_s2(r));
    }
    for (int i = 0; i < N; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      m.X[k] = joint_transform<S>(i, q(i));
      const spatial::Vec6<T> s = motion_subspace<T>(i);
      const spatial::Vec6<S> s_dq = spatial::scaled(s, dq(i));
      m.v[k] = spatial::plus(m.X[k].motion_to_child(v_prev), s_dq);
      m.w[k] = spatial::plus(m.X[k].motion_to_child(w_prev), spatial::scaled(s, v(i)));
      m.alpha[k] = spatial::plus(spatial::plus(m.X[k].motion_to_child(alpha_prev), spatial::scaled(s, a(i))),
                                 spatial::cross_motion<S>(m.w[k], s_dq));
      v_prev = m.v[k];
      w_prev = m.w[k];
      alpha_prev = m.alpha[k];
    }
    return m;
  }
};

}  // namespace fj
