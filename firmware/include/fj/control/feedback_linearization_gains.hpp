#pragma once
// Outer-loop gains of the feedback-linearising law: per joint, the link error e = q_l - q_ld
// obeys e'''' + k3 e''' + k2 e'' + k1 e' + k0 e = 0, which is exponentially stable iff the
// quartic is Hurwitz. Routh-Hurwitz for s^4 + k3 s^3 + k2 s^2 + k1 s + k0:
//   all k_i > 0,   k3 k2 > k1,   k3 k2 k1 > k1^2 + k3^2 k0.
// Default: all four poles at -10 rad/s, (s + 10)^4 = s^4 + 40 s^3 + 600 s^2 + 4000 s + 10^4,
// a bandwidth far below the 1 kHz tick (the law cancels the 35-58 rad/s joint resonances of the
// Section 5 arm, so they do not bound it; model error and the torque hold do).
#include <cmath>

#include "fj/config_status.hpp"
#include "fj/math/checks.hpp"
#include "fj/math/types.hpp"

namespace fj {

template <class T, int N>
struct FeedbackLinearizationGains {
  Vec<T, N> k0_per_s4 = Vec<T, N>::Constant(T(10000));
  Vec<T, N> k1_per_s3 = Vec<T, N>::Constant(T(4000));
  Vec<T, N> k2_per_s2 = Vec<T, N>::Constant(T(600));
  Vec<T, N> k3_per_s = Vec<T, N>::Constant(T(40));

  // All poles of every joint at -lambda: coefficients of (s + lambda)^4.
  static FeedbackLinearizationGains all_poles_at(T lambda_rad_s) {
    FeedbackLinearizationGains g;
    const T l = lambda_rad_s;
    g.k0_per_s4.setConstant(l * l * l * l);
    g.k1_per_s3.setConstant(T(4) * l * l * l);
    g.k2_per_s2.setConstant(T(6) * l * l);
    g.k3_per_s.setConstant(T(4) * l);
    return g;
  }

  ConfigStatus validate() const {
    const ConfigStatus positive = first_error({check_all_positive(k0_per_s4, "gains.k0_per_s4"),
                                               check_all_positive(k1_per_s3, "gains.k1_per_s3"),
                                               check_all_positive(k2_per_s2, "gains.k2_per_s2"),
                                               check_all_positive(k3_per_s, "gains.k3_per_s")});
    if (!positive.ok()) return positive;
    for (int i = 0; i < N; ++i) {
      const T a0 = k0_per_s4(i), a1 = k1_per_s3(i), a2 = k2_per_s2(i), a3 = k3_per_s(i);
      if (!(a3 * a2 > a1) || !(a3 * a2 * a1 > a1 * a1 + a3 * a3 * a0))
        return {ConfigError::kOutOfRange, "gains.k_hurwitz"};
    }
    return {};
  }
};

}  // namespace fj
