#pragma once
// The generated closed form `CF` (fj-chain-codegen) against the SerialChain it came from, at
// seeded random states: M, C q', g and C q' + g to 1e-12 relative in norm, M positive definite.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cstdio>
#include <random>

#include "fj/model/serial_chain.hpp"

namespace fj::test {

template <class CF, int N>
void expect_closed_form_equals_chain(const SerialChain<double, N>& c, int states) {
  static_assert(CF::kDof == N);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  double worst_m = 0.0, worst_c = 0.0, worst_g = 0.0, worst_b = 0.0;
  for (int k = 0; k < states; ++k) {
    Vec<double, N> q, dq;
    for (int i = 0; i < N; ++i) {
      q(i) = u(rng);
      dq(i) = u(rng);
    }
    const SquareMat<double, N> m = CF::template inertia<double>(q);
    const SquareMat<double, N> m_ref = c.inertia(q);
    const Vec<double, N> g_ref = c.gravity(q);
    const Vec<double, N> b_ref = c.bias(q, dq);
    worst_m = std::max(worst_m, (m - m_ref).norm() / m_ref.norm());
    worst_c = std::max(worst_c, (CF::template coriolis_dq<double>(q, dq) - (b_ref - g_ref)).norm() / (b_ref - g_ref).norm());
    worst_g = std::max(worst_g, (CF::template gravity<double>(q) - g_ref).norm() / g_ref.norm());
    worst_b = std::max(worst_b, (CF::template bias<double>(q, dq) - b_ref).norm() / b_ref.norm());
    const bool positive_definite = Eigen::LLT<SquareMat<double, N>>(m).info() == Eigen::Success;
    EXPECT_TRUE(positive_definite) << "M not positive definite at state " << k;
  }
  EXPECT_LT(worst_m, 1e-12);
  EXPECT_LT(worst_c, 1e-12);
  EXPECT_LT(worst_g, 1e-12);
  EXPECT_LT(worst_b, 1e-12);
  std::printf("closed form vs SerialChain<%d>, %d states: worst relative gap M %.2e, C dq %.2e, g %.2e, bias %.2e\n", N,
              states, worst_m, worst_c, worst_g, worst_b);
}

}  // namespace fj::test
