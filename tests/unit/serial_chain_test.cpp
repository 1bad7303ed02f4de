// The generic serial chain (fj/model/serial_chain.hpp) on seeded random chains of 1, 3 and 7
// joints (revolute and prismatic), and on the paper's two-link arm:
//   - M symmetric positive definite; Y theta = M a + C v + g; g = dU/dq;
//   - C equals the Christoffel symbols of M, C_ij = sum_k Gamma_ijk dq_k with
//     Gamma_ijk = (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) / 2, the partial derivatives of M
//     taken exactly on first-order jets; hence M' - 2C is skew;
//   - the two-link planar arm built as a chain equals TwoLinkPlanarArm to 1e-12;
//   - float agrees with double; no heap in any of the model's functions.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Eigenvalues>

#include "alloc_trap.hpp"
#include "fj/math/jet.hpp"
#include "fj/model/serial_chain.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "chain_cases.hpp"
#include "random_chain.hpp"

namespace fj {
namespace {

using test::random_vec;

// dM/dq_k, exactly: M e_j = dynamics(q, 0, 0, e_j) without gravity, on jets seeded along e_k.
template <int N>
SquareMat<double, N> inertia_partial(const SerialChain<double, N>& c, const Vec<double, N>& q, int k) {
  using J = Jet<double, 1>;
  Vec<J, N> qj, zero;
  for (int i = 0; i < N; ++i) {
    qj(i).c = {q(i), i == k ? 1.0 : 0.0};
    zero(i) = J(0.0);
  }
  SquareMat<double, N> dM;
  for (int j = 0; j < N; ++j) {
    Vec<J, N> e = zero;
    e(j) = J(1.0);
    const Vec<J, N> col = c.template dynamics<J>(qj, zero, zero, e, false);
    for (int i = 0; i < N; ++i) dM(i, j) = col(i).c[1];
  }
  return dM;
}

template <int N>
void check_chain(const SerialChain<double, N>& c, std::uint64_t seed, int trials) {
  ASSERT_TRUE(c.validate().ok()) << c.validate().field;
  std::mt19937_64 rng(seed);
  for (int t = 0; t < trials; ++t) {
    const Vec<double, N> q = random_vec<N>(rng, 3.0), dq = random_vec<N>(rng, 3.0), v = random_vec<N>(rng, 3.0),
                         a = random_vec<N>(rng, 3.0);
    const SquareMat<double, N> M = c.inertia(q);
    const double scale = 1.0 + M.norm();
    EXPECT_LT((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-13 * scale);
    const Eigen::SelfAdjointEigenSolver<SquareMat<double, N>> eig(M);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 1e-6);
    // CRBA equals the Newton-Euler columns.
    for (int j = 0; j < N; ++j) {
      const Vec<double, N> col = c.template dynamics<double>(q, Vec<double, N>::Zero(), Vec<double, N>::Zero(),
                                            Vec<double, N>::Unit(j), false);
      EXPECT_LT((col - M.col(j)).cwiseAbs().maxCoeff(), 1e-12 * scale);
    }
    // Christoffel symbols.
    std::array<SquareMat<double, N>, N> dM;
    for (int k = 0; k < N; ++k) dM[static_cast<std::size_t>(k)] = inertia_partial<N>(c, q, k);
    SquareMat<double, N> C_christoffel = SquareMat<double, N>::Zero();
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j)
        for (int k = 0; k < N; ++k)
          C_christoffel(i, j) += 0.5 *
                                 (dM[static_cast<std::size_t>(k)](i, j) + dM[static_cast<std::size_t>(j)](i, k) -
                                  dM[static_cast<std::size_t>(i)](j, k)) *
                                 dq(k);
    const SquareMat<double, N> C = c.coriolis(q, dq);
    const double cscale = scale * (1.0 + dq.norm());
    EXPECT_LT((C - C_christoffel).cwiseAbs().maxCoeff(), 1e-12 * cscale) << "trial " << t;
    SquareMat<double, N> dM_dt = SquareMat<double, N>::Zero();
    for (int k = 0; k < N; ++k) dM_dt += dM[static_cast<std::size_t>(k)] * dq(k);
    const SquareMat<double, N> Nskew = dM_dt - 2.0 * C;
    EXPECT_LT((Nskew + Nskew.transpose()).cwiseAbs().maxCoeff(), 1e-11 * cscale);
    // The regressor and the bias.
    const Vec<double, N> lhs = M * a + C * v + c.gravity(q);
    const Vec<double, N> rhs = c.regressor(q, dq, v, a) * c.theta;
    EXPECT_LT((lhs - rhs).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + lhs.norm()));
    EXPECT_LT((c.bias(q, dq) - (C * dq + c.gravity(q))).cwiseAbs().maxCoeff(), 1e-12 * cscale);
    // g = dU/dq by central differences (error O(h^2)).
    for (int i = 0; i < N; ++i) {
      const Vec<double, N> e = 1e-6 * Vec<double, N>::Unit(i);
      const double dU = (c.potential_energy_J(q + e) - c.potential_energy_J(q - e)) / 2e-6;
      EXPECT_NEAR(dU, c.gravity(q)(i), 1e-6 * (1.0 + std::abs(dU)));
    }
  }
}

TEST(SerialChain, OneJointChainsSatisfyTheModelProperties) {
  check_chain(test::random_chain<1>(11, false), 1, 50);
}
TEST(SerialChain, ThreeJointRevoluteChainsSatisfyTheModelProperties) {
  for (std::uint64_t s = 0; s < 5; ++s) check_chain(test::random_chain<3>(100 + s, false), s, 40);
}
TEST(SerialChain, ThreeJointChainsWithAPrismaticJointSatisfyTheModelProperties) {
  for (std::uint64_t s = 0; s < 5; ++s) check_chain(test::random_chain<3>(200 + s, true), s, 40);
}
TEST(SerialChain, SevenJointChainsSatisfyTheModelProperties) {
  for (std::uint64_t s = 0; s < 3; ++s) check_chain(test::random_chain<7>(300 + s, true), s, 20);
}

TEST(SerialChain, PaperArmAsAChainEqualsTheHandWrittenTwoLinkModel) {
  const TwoLinkPhysicalParams<double> p{};
  const SerialChain<double, 2> c = test::paper_arm_as_chain<double>(p);
  const TwoLinkPlanarArm<double> arm = TwoLinkPlanarArm<double>::from_physical(p);
  std::mt19937_64 rng(7);
  double worst = 0;
  for (int t = 0; t < 500; ++t) {
    const Vec<double, 2> q = random_vec<2>(rng, 4.0), dq = random_vec<2>(rng, 4.0), v = random_vec<2>(rng, 4.0),
                         a = random_vec<2>(rng, 4.0);
    worst = std::max(worst, (c.inertia(q) - arm.inertia(q)).cwiseAbs().maxCoeff());
    worst = std::max(worst, (c.coriolis(q, dq) - arm.coriolis(q, dq)).cwiseAbs().maxCoeff());
    worst = std::max(worst, (c.gravity(q) - arm.gravity(q)).cwiseAbs().maxCoeff());
    worst = std::max(worst, (c.regressor(q, dq, v, a) * c.theta - arm.regressor(q, dq, v, a) * arm.theta)
                                .cwiseAbs()
                                .maxCoeff());
    // Potential energies differ by a constant (zero levels); their differences agree.
    const Vec<double, 2> q0 = Vec<double, 2>::Zero();
    worst = std::max(worst, std::abs((c.potential_energy_J(q) - c.potential_energy_J(q0)) -
                                     (arm.potential_energy_J(q) - arm.potential_energy_J(q0))));
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(SerialChain, FloatAgreesWithDouble) {
  const SerialChain<double, 7> cd = test::random_chain<7>(5, true);
  SerialChain<float, 7> cf;
  for (std::size_t i = 0; i < 7; ++i) {
    cf.joints[i].kind = cd.joints[i].kind;
    cf.joints[i].origin_R = cd.joints[i].origin_R.cast<float>();
    cf.joints[i].origin_p_m = cd.joints[i].origin_p_m.cast<float>();
    cf.joints[i].axis = cd.joints[i].axis.cast<float>();
  }
  cf.theta = cd.theta.cast<float>();
  std::mt19937_64 rng(9);
  for (int t = 0; t < 20; ++t) {
    const Vec<double, 7> q = random_vec<7>(rng, 3.0), dq = random_vec<7>(rng, 2.0);
    const Vec<double, 7> bd = cd.bias(q, dq);
    const Vec<float, 7> bf = cf.bias(q.cast<float>(), dq.cast<float>());
    EXPECT_LT((bf.cast<double>() - bd).norm(), 1e-4 * (1.0 + bd.norm()));
    EXPECT_LT((cf.inertia(q.cast<float>()).cast<double>() - cd.inertia(q)).norm(), 1e-5 * (1.0 + cd.inertia(q).norm()));
  }
}

TEST(SerialChain, NoHeapInAnyModelFunction) {
  const SerialChain<double, 7> c = test::random_chain<7>(3, true);
  const Vec<double, 7> q = Vec<double, 7>::Constant(0.3), dq = Vec<double, 7>::Constant(-0.2);
  double sink = 0;
  fj::test::NoHeapScope scope;
  sink += c.inertia(q).sum() + c.coriolis(q, dq).sum() + c.gravity(q).sum() + c.bias(q, dq).sum();
  sink += c.regressor(q, dq, dq, q).sum() + c.potential_energy_J(q);
  Vec<Jet<double, 2>, 7> qj;
  for (int i = 0; i < 7; ++i) qj(i) = Jet<double, 2>::from_derivatives(q(i), dq(i), 0.1);
  sink += c.regressor(qj, qj, qj, qj)(0, 0).c[2];
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(SerialChain, ValidateNamesTheBadField) {
  SerialChain<double, 3> c = test::random_chain<3>(1, false);
  EXPECT_TRUE(c.validate().ok());
  c.joints[1].axis = Eigen::Vector3d(0, 0, 2);
  EXPECT_EQ(c.validate().error, ConfigError::kOutOfRange);
  c = test::random_chain<3>(1, false);
  c.link_params(2)(0) = 0;
  EXPECT_EQ(c.validate().error, ConfigError::kNotPositive);
  c = test::random_chain<3>(1, false);
  c.theta(4) = std::nan("");
  EXPECT_EQ(c.validate().error, ConfigError::kNonFinite);
}

}  // namespace
}  // namespace fj
