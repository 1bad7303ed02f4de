#pragma once
// Small validation helpers shared by every configuration struct of the core.
#include <cmath>
#include <initializer_list>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "fj/config_status.hpp"

namespace fj {

// Every coefficient finite. Branch-free, as it runs on every tick: x * 0 is (signed) zero for a
// finite x and NaN for an infinite or NaN one, so the sum of those products is zero iff every
// coefficient is finite (IEEE 754 arithmetic; the project never builds with -ffast-math, which
// would fold x * 0 to 0). One multiply-add per coefficient, where a std::isfinite test and
// branch each cost about five instructions on the Cortex-M4F.
template <class Derived>
constexpr bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  using T = typename Derived::Scalar;
  T zero_if_finite(0);
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) zero_if_finite += m(i, j) * T(0);
  return zero_if_finite == T(0);
}

// Symmetric (to a relative 1e-6) and positive definite (Cholesky succeeds).
template <class Derived>
bool is_symmetric_positive_definite(const Eigen::MatrixBase<Derived>& m) {
  using T = typename Derived::Scalar;
  if (!all_finite(m)) return false;
  const T scale = m.cwiseAbs().maxCoeff();
  if (!(scale > T(0))) return false;
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > T(1e-6) * scale) return false;
  // Cholesky, unblocked, on a copy: succeeds iff every pivot is > 0 (Eigen's LLT criterion).
  // Not Eigen::LLT: above 32 rows it factorises by blocks through level-3 triangular solves,
  // whose blocking buffers come from the heap (a 70 x 70 Gamma_theta pulled malloc into the
  // 7-joint target image).
  using std::sqrt;
  typename Derived::PlainObject a = m;
  const Eigen::Index n = a.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    T d = a(j, j);
    for (Eigen::Index k = 0; k < j; ++k) d -= a(j, k) * a(j, k);
    if (!(d > T(0))) return false;
    const T l = sqrt(d);
    a(j, j) = l;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      T v = a(i, j);
      for (Eigen::Index k = 0; k < j; ++k) v -= a(i, k) * a(j, k);
      a(i, j) = v / l;
    }
  }
  return true;
}

template <class T>
constexpr ConfigStatus check_finite_positive(T v, const char* field) {
  if (!std::isfinite(v)) return {ConfigError::kNonFinite, field};
  if (!(v > T(0))) return {ConfigError::kNotPositive, field};
  return {};
}

// Chains checks: the first failing one wins. Usage: `return first_error({check_a(), ...});`
constexpr ConfigStatus first_error(std::initializer_list<ConfigStatus> checks) {
  for (const auto& c : checks)
    if (!c.ok()) return c;
  return {};
}

template <class Derived>
ConfigStatus check_spd(const Eigen::MatrixBase<Derived>& m, const char* field) {
  if (!all_finite(m)) return {ConfigError::kNonFinite, field};
  if (!is_symmetric_positive_definite(m)) return {ConfigError::kNotPositiveDefinite, field};
  return {};
}

template <class Derived>
ConfigStatus check_finite(const Eigen::MatrixBase<Derived>& m, const char* field) {
  if (!all_finite(m)) return {ConfigError::kNonFinite, field};
  return {};
}

template <class Derived>
ConfigStatus check_all_positive(const Eigen::MatrixBase<Derived>& m, const char* field) {
  if (!all_finite(m)) return {ConfigError::kNonFinite, field};
  if (!(m.minCoeff() > typename Derived::Scalar(0))) return {ConfigError::kNotPositive, field};
  return {};
}

}  // namespace fj
