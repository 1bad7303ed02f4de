// all_finite (fj/math/checks.hpp), branch-free: true exactly when no coefficient is NaN or +-inf,
// wherever the bad coefficient sits, for float and double, and with signed zeros and the
// extremes of the finite range (whose products with zero stay zero). is_symmetric_positive_definite
// (its packed, heap-free Cholesky) against the eigenvalues, on seeded random matrices up to the
// 7-joint arm's 70 x 70 Gamma_theta.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <limits>
#include <random>

#include "fj/math/checks.hpp"
#include "fj/math/types.hpp"

namespace fj {
namespace {

template <class T>
void check_all_finite_on() {
  using L = std::numeric_limits<T>;
  Mat<T, 3, 4> m;
  m << T(1), T(-0.0), L::max(), -L::max(),  //
      L::min(), L::denorm_min(), T(0), T(-7),  //
      T(3), T(1e-30), T(-1e30), L::lowest();
  EXPECT_TRUE(all_finite(m));
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    for (const T bad : {L::quiet_NaN(), L::infinity(), -L::infinity()}) {
      Mat<T, 3, 4> b = m;
      b.data()[i] = bad;
      EXPECT_FALSE(all_finite(b)) << "coefficient " << i << " = " << bad;
    }
  }
  // +inf and -inf together: their products with zero are NaN too, never a cancelling sum.
  Vec<T, 2> pair(L::infinity(), -L::infinity());
  EXPECT_FALSE(all_finite(pair));
}

TEST(AllFinite, FloatIsExactlyTheAbsenceOfNanAndInf) { check_all_finite_on<float>(); }
TEST(AllFinite, DoubleIsExactlyTheAbsenceOfNanAndInf) { check_all_finite_on<double>(); }

template <int N>
void check_spd_against_eigenvalues(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 20; ++trial) {
    SquareMat<double, N> b;
    for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = normal(rng);
    const SquareMat<double, N> s = b * b.transpose() + SquareMat<double, N>::Identity();
    // The reference eigenvalues in one dynamic-size solver (one instantiation for every N: a
    // fixed 70 x 70 solver took most of this file's 21 s compile under the sanitizers).
    const Eigen::MatrixXd s_dynamic = s;
    const double lambda_min = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s_dynamic).eigenvalues()(0);
    const double margin = 1e-3 * s.cwiseAbs().maxCoeff();
    // Shifted to a smallest eigenvalue of +margin (definite) and -margin (indefinite).
    const SquareMat<double, N> definite = s - (lambda_min - margin) * SquareMat<double, N>::Identity();
    const SquareMat<double, N> indefinite = s - (lambda_min + margin) * SquareMat<double, N>::Identity();
    EXPECT_TRUE(is_symmetric_positive_definite(definite)) << N << " x " << N << ", trial " << trial;
    EXPECT_FALSE(is_symmetric_positive_definite(indefinite)) << N << " x " << N << ", trial " << trial;
    if constexpr (N > 1) {  // asymmetric beyond the 1e-6 tolerance
      SquareMat<double, N> skew = definite;
      skew(0, N - 1) += 1e-3 * s.cwiseAbs().maxCoeff();
      EXPECT_FALSE(is_symmetric_positive_definite(skew));
    }
    EXPECT_TRUE(is_symmetric_positive_definite(definite.template cast<float>().eval()));
  }
}

TEST(SymmetricPositiveDefinite, AgreesWithTheEigenvaluesUpTo70x70) {
  std::mt19937 rng(20261221);
  check_spd_against_eigenvalues<1>(rng);
  check_spd_against_eigenvalues<3>(rng);
  check_spd_against_eigenvalues<10>(rng);
  check_spd_against_eigenvalues<70>(rng);
}

}  // namespace
}  // namespace fj
