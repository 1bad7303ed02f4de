#pragma once
// A C^4 rest-to-rest move from start_rad to goal_rad beginning at start_s and lasting
// duration_s: q(t) = start + (goal - start) p(u), u = (t - start_s) / duration_s clamped to [0, 1],
// with the degree-9 polynomial p(u) = 126u^5 - 420u^6 + 540u^7 - 315u^8 + 70u^9, the unique one
// with p(0) = 0, p(1) = 1 and derivatives 1..4 zero at both ends (p'(u) = 630 u^4 (1 - u)^4).
// Outside the move the trajectory rests, so it is C^4 for all t. u is computed from the time
// since start_s (RunTime::seconds_after), which keeps full resolution near the move at any run
// length.
#include <array>

#include "fj/config_status.hpp"
#include "fj/math/checks.hpp"
#include "fj/trajectory/run_time.hpp"
#include "fj/trajectory/trajectory_sample.hpp"

namespace fj {

template <class T, int N>
struct RestToRest {
  Vec<T, N> start_rad = Vec<T, N>::Zero();
  Vec<T, N> goal_rad = Vec<T, N>::Zero();
  T start_s = T(0);
  T duration_s = T(1);

  ConfigStatus validate() const {
    return first_error({check_finite(start_rad, "trajectory.start_rad"),
                        check_finite(goal_rad, "trajectory.goal_rad"),
                        std::isfinite(start_s)
                            ? ConfigStatus{}
                            : ConfigStatus{ConfigError::kNonFinite, "trajectory.start_s"},
                        check_finite_positive(duration_s, "trajectory.duration_s")});
  }

  // k-th derivative of p at u, k = 0..4 (Horner on the differentiated coefficients).
  static T profile(T u, int k) {
    std::array<T, 10> c{T(0), T(0), T(0), T(0), T(0), T(126), T(-420), T(540), T(-315), T(70)};
    for (int d = 0; d < k; ++d) {
      for (std::size_t i = 0; i + 1 < c.size(); ++i) c[i] = c[i + 1] * T(static_cast<int>(i + 1));
      c[c.size() - 1] = T(0);
    }
    T acc = T(0);
    for (std::size_t i = c.size(); i-- > 0;) acc = acc * u + c[i];
    return acc;
  }

  TrajectorySample<T, N> sample(const RunTime<T>& t) const {
    T u = t.seconds_after(start_s) / duration_s;
    const bool moving = u > T(0) && u < T(1);
    if (u < T(0)) u = T(0);
    if (u > T(1)) u = T(1);
    const Vec<T, N> delta = goal_rad - start_rad;
    TrajectorySample<T, N> d;
    d.q_rad = start_rad + delta * profile(u, 0);
    if (moving) {
      const T inv = T(1) / duration_s;
      d.dq_rad_s = delta * (profile(u, 1) * inv);
      d.ddq_rad_s2 = delta * (profile(u, 2) * inv * inv);
      d.d3q_rad_s3 = delta * (profile(u, 3) * inv * inv * inv);
      d.d4q_rad_s4 = delta * (profile(u, 4) * inv * inv * inv * inv);
    }
    return d;
  }
};

}  // namespace fj
