#pragma once
// Spatial (6D) vector algebra for the serial-chain model, in the convention of Featherstone,
// "Rigid Body Dynamics Algorithms" (2008): motion vectors [omega; v] and force vectors [n; f],
// angular part first, each expressed in a body's own frame. Templated on the scalar so the
// same code runs on float, double and jets (fj/math/jet.hpp); only +, -, * are used, and no
// Eigen expression mixes two scalar types.
#include <utility>

#include "fj/math/types.hpp"

namespace fj::spatial {

template <class S>
using Vec3 = Vec<S, 3>;
template <class S>
using Mat3 = SquareMat<S, 3>;
template <class S>
using Vec6 = Vec<S, 6>;

// The product type of a and b: a constant (T) times a jet is a jet, computed without promoting
// the constant to a jet (fj/math/jet.hpp's mixed operators), which halves the work of a
// second-order jet product.
template <class A, class B>
using Product = decltype(std::declval<A>() * std::declval<B>());

// Everything below is element by element and forced inline: on jets, Eigen's 3-vector
// expressions are neither vectorised nor inlined by GCC (measured with perf on fj_bench), and
// GCC 12 reports a false array-bounds error on Eigen's packet copies between 3- and 6-vectors
// of float.
template <class A, class B>
FJ_ALWAYS_INLINE Vec3<Product<A, B>> cross(const Vec3<A>& a, const Vec3<B>& b) {
  return Vec3<Product<A, B>>(a(1) * b(2) - a(2) * b(1), a(2) * b(0) - a(0) * b(2), a(0) * b(1) - a(1) * b(0));
}
// m v and m^T v.
template <class A, class B>
FJ_ALWAYS_INLINE Vec3<Product<A, B>> times(const Mat3<A>& m, const Vec3<B>& v) {
  return Vec3<Product<A, B>>(m(0, 0) * v(0) + m(0, 1) * v(1) + m(0, 2) * v(2),
                             m(1, 0) * v(0) + m(1, 1) * v(1) + m(1, 2) * v(2),
                             m(2, 0) * v(0) + m(2, 1) * v(1) + m(2, 2) * v(2));
}
template <class A, class B>
FJ_ALWAYS_INLINE Vec3<Product<A, B>> transpose_times(const Mat3<A>& m, const Vec3<B>& v) {
  return Vec3<Product<A, B>>(m(0, 0) * v(0) + m(1, 0) * v(1) + m(2, 0) * v(2),
                             m(0, 1) * v(0) + m(1, 1) * v(1) + m(2, 1) * v(2),
                             m(0, 2) * v(0) + m(1, 2) * v(1) + m(2, 2) * v(2));
}
// a b for 3x3 matrices.
template <class A, class B>
FJ_ALWAYS_INLINE Mat3<Product<A, B>> times(const Mat3<A>& a, const Mat3<B>& b) {
  Mat3<Product<A, B>> r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = a(i, 0) * b(0, j) + a(i, 1) * b(1, j) + a(i, 2) * b(2, j);
  }
  return r;
}
// x * v for a scalar x and a 6-vector v (either may be the constant).
template <class A, class B>
FJ_ALWAYS_INLINE Vec6<Product<A, B>> scaled(const Vec6<A>& v, const B& x) {
  Vec6<Product<A, B>> r;
  for (int i = 0; i < 6; ++i) r(i) = v(i) * x;
  return r;
}
template <class A, class B>
FJ_ALWAYS_INLINE Product<A, B> dot(const Vec6<A>& a, const Vec6<B>& b) {
  Product<A, B> r = a(0) * b(0);
  for (int i = 1; i < 6; ++i) r += a(i) * b(i);
  return r;
}
template <class S>
FJ_ALWAYS_INLINE Vec6<S> plus(const Vec6<S>& a, const Vec6<S>& b) {
  Vec6<S> r;
  for (int i = 0; i < 6; ++i) r(i) = a(i) + b(i);
  return r;
}

template <class S>
FJ_ALWAYS_INLINE Vec3<S> angular(const Vec6<S>& x) {
  return Vec3<S>(x(0), x(1), x(2));
}
template <class S>
FJ_ALWAYS_INLINE Vec3<S> linear(const Vec6<S>& x) {
  return Vec3<S>(x(3), x(4), x(5));
}
template <class S>
FJ_ALWAYS_INLINE Vec6<S> stack(const Vec3<S>& top, const Vec3<S>& bottom) {
  Vec6<S> x;
  for (int i = 0; i < 3; ++i) {
    x(i) = top(i);
    x(3 + i) = bottom(i);
  }
  return x;
}

// Motion cross product v x m.
template <class S>
FJ_ALWAYS_INLINE Vec6<S> cross_motion(const Vec6<S>& v, const Vec6<S>& m) {
  const Vec3<S> w = angular(v);
  const Vec3<S> wxl = cross(w, linear(m));
  const Vec3<S> lxw = cross(linear(v), angular(m));
  return stack<S>(cross(w, angular(m)), Vec3<S>(wxl(0) + lxw(0), wxl(1) + lxw(1), wxl(2) + lxw(2)));
}

// Force cross product v x* f.
template <class S>
FJ_ALWAYS_INLINE Vec6<S> cross_force(const Vec6<S>& v, const Vec6<S>& f) {
  const Vec3<S> w = angular(v);
  const Vec3<S> wxn = cross(w, angular(f));
  const Vec3<S> lxf = cross(linear(v), linear(f));
  return stack<S>(Vec3<S>(wxn(0) + lxf(0), wxn(1) + lxf(1), wxn(2) + lxf(2)), cross(w, linear(f)));
}

// The Plücker transform from a parent frame to a child frame whose axes, expressed in the
// parent, are the columns of R, and whose origin is at p (parent coordinates):
//   X = [[E, 0], [-E p~, E]] with E = R^T.
template <class S>
struct Transform {
  Mat3<S> R = Mat3<S>::Identity();  // child axes in parent coordinates
  Vec3<S> p = Vec3<S>::Zero();      // child origin in parent coordinates [m]

  // X m: a motion vector from parent to child coordinates.
  FJ_ALWAYS_INLINE Vec6<S> motion_to_child(const Vec6<S>& m) const {
    const Vec3<S> w = angular(m);
    const Vec3<S> pxw = cross(p, w);
    const Vec3<S> lin(m(3) - pxw(0), m(4) - pxw(1), m(5) - pxw(2));
    return stack<S>(transpose_times(R, w), transpose_times(R, lin));
  }
  // X^T f: a force vector from child to parent coordinates.
  FJ_ALWAYS_INLINE Vec6<S> force_to_parent(const Vec6<S>& f) const {
    const Vec3<S> lin = times(R, linear(f));
    const Vec3<S> rn = times(R, angular(f));
    const Vec3<S> pxl = cross(p, lin);
    return stack<S>(Vec3<S>(rn(0) + pxl(0), rn(1) + pxl(1), rn(2) + pxl(2)), lin);
  }
};

// The ten inertial parameters of one rigid body, in its own frame:
//   pi = [m, h_x, h_y, h_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz]
// with h = m c (c the centre of mass) and I the rotational inertia about the frame's origin
// (I = I_c + m (|c|^2 1 - c c^T)). The spatial inertia is [[I, h~], [h~^T, m 1]].
inline constexpr int kBodyParams = 10;

// I(pi) a for a motion vector a = [w; v]:  [I w + h x v;  m v - h x w]. pi's scalar may be the
// constant one (a model's parameters times a jet motion).
template <class S, class P>
FJ_ALWAYS_INLINE Vec6<S> inertia_times(const P& pi, const Vec6<S>& a) {
  const Vec3<S> w = angular(a);
  const Vec3<S> v = linear(a);
  const Vec3<typename P::Scalar> h(pi(1), pi(2), pi(3));
  const Vec3<S> hxv = cross(h, v);
  const Vec3<S> hxw = cross(h, w);
  Vec6<S> r;
  r(0) = pi(4) * w(0) + pi(5) * w(1) + pi(6) * w(2) + hxv(0);
  r(1) = pi(5) * w(0) + pi(7) * w(1) + pi(8) * w(2) + hxv(1);
  r(2) = pi(6) * w(0) + pi(8) * w(1) + pi(9) * w(2) + hxv(2);
  for (int i = 0; i < 3; ++i) r(3 + i) = pi(0) * v(i) - hxw(i);
  return r;
}

// A body's ten parameters in its own (child) frame moved to the parent frame of the transform x
// (x.R: the child's axes in the parent, x.p: its origin there), with c = R h:
//   m' = m,  h' = c + m p,  I' = R I R^T + m (|p|^2 1 - p p^T) - (c p^T + p c^T) + 2 (p . c) 1
// (the parallel-axis theorem for a first moment that need not be at the origin).
template <class T>
Vec<T, kBodyParams> inertia_to_parent(const Vec<T, kBodyParams>& pi, const Transform<T>& x) {
  const T m = pi(0);
  const Vec3<T> c = times(x.R, Vec3<T>(pi(1), pi(2), pi(3)));
  const Vec3<T>& p = x.p;
  Mat3<T> I;
  I << pi(4), pi(5), pi(6), pi(5), pi(7), pi(8), pi(6), pi(8), pi(9);
  const T diag = m * p.squaredNorm() + T(2) * p.dot(c);
  const Mat3<T> Ip = x.R * I * x.R.transpose() - m * (p * p.transpose()) - (c * p.transpose() + p * c.transpose()) +
                     diag * Mat3<T>::Identity();
  Vec<T, kBodyParams> out;
  out << m, c(0) + m * p(0), c(1) + m * p(1), c(2) + m * p(2), Ip(0, 0), Ip(0, 1), Ip(0, 2), Ip(1, 1), Ip(1, 2),
      Ip(2, 2);
  return out;
}

// The 6x10 matrix A(a) with I(pi) a = A(a) pi.
template <class S>
Mat<S, 6, kBodyParams> inertia_regressor(const Vec6<S>& a) {
  const S z(0);
  const Vec3<S> w = angular(a);
  const Vec3<S> v = linear(a);
  Mat<S, 6, kBodyParams> A;
  // m:  [0; v]
  // h:  top h x v = -v~ h, bottom -h x w = w~ h
  // I:  top [[wx, wy, wz, 0, 0, 0], [0, wx, 0, wy, wz, 0], [0, 0, wx, 0, wy, wz]]
  A << z, z, v(2), -v(1), w(0), w(1), w(2), z, z, z,  //
      z, -v(2), z, v(0), z, w(0), z, w(1), w(2), z,   //
      z, v(1), -v(0), z, z, z, w(0), z, w(1), w(2),   //
      v(0), z, -w(2), w(1), z, z, z, z, z, z,         //
      v(1), w(2), z, -w(0), z, z, z, z, z, z,         //
      v(2), -w(1), w(0), z, z, z, z, z, z, z;
  return A;
}

// d(b . I(pi) a)/d pi for a motion vector a = [w; v] and b = [beta; gamma] (b . f pairs a
// motion with a force): A(a)^T b without forming A(a). From b . I a = beta . (I w) +
// h . (v x beta) + m gamma . v - h . (w x gamma).
template <class S>
Vec<S, kBodyParams> inertia_gradient(const Vec6<S>& a, const Vec6<S>& b) {
  const Vec3<S> w = angular(a);
  const Vec3<S> v = linear(a);
  const Vec3<S> beta = angular(b);
  const Vec3<S> gamma = linear(b);
  const Vec3<S> vxb = cross(v, beta);
  const Vec3<S> wxg = cross(w, gamma);
  const Vec3<S> h(vxb(0) - wxg(0), vxb(1) - wxg(1), vxb(2) - wxg(2));
  Vec<S, kBodyParams> g;
  g << gamma.dot(v), h(0), h(1), h(2), beta(0) * w(0), beta(0) * w(1) + beta(1) * w(0),
      beta(0) * w(2) + beta(2) * w(0), beta(1) * w(1), beta(1) * w(2) + beta(2) * w(1), beta(2) * w(2);
  return g;
}

}  // namespace fj::spatial
