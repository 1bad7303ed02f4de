#pragma once
// q_i(t) = offset_i + amplitude_i sin(frequency_i t + phase_i), all derivatives bounded.
// The paper's Section 5 trajectory is offset = [1, 1.2], amplitude = [-0.5, -0.4], frequency 1.
// At an exact run time the phase is frequency_i t taken as a wrapped 64-bit fraction of a cycle
// (RunTime::phase_fraction: integer ticks times an integer step), so the argument of sin stays
// within [-pi, pi) + phase_i and keeps its resolution at any run length; at a time in seconds it
// is frequency_i t in T.
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "fj/config_status.hpp"
#include "fj/math/checks.hpp"
#include "fj/math/sin_cos.hpp"
#include "fj/trajectory/run_time.hpp"
#include "fj/trajectory/trajectory_sample.hpp"

namespace fj {

template <class T, int N>
struct Sinusoid {
  Vec<T, N> offset_rad = Vec<T, N>::Zero();
  Vec<T, N> amplitude_rad = Vec<T, N>::Zero();
  Vec<T, N> frequency_rad_s = Vec<T, N>::Ones();
  Vec<T, N> phase_rad = Vec<T, N>::Zero();

  ConfigStatus validate() const {
    return first_error({check_finite(offset_rad, "trajectory.offset_rad"),
                        check_finite(amplitude_rad, "trajectory.amplitude_rad"),
                        check_finite(frequency_rad_s, "trajectory.frequency_rad_s"),
                        check_finite(phase_rad, "trajectory.phase_rad")});
  }

  TrajectorySample<T, N> sample(const RunTime<T>& t) const {
    TrajectorySample<T, N> d;
    // Joints that share frequency and phase (the paper's two) share one sin_cos: the same
    // argument, so the same values, bit for bit.
    SinCos<T> sc{T(0), T(1)};
    T arg_of_sc = std::numeric_limits<T>::quiet_NaN();
    for (int i = 0; i < N; ++i) {
      const T w = frequency_rad_s(i);
      const T a = amplitude_rad(i);
      const T arg = t.exact() ? phase_angle_rad(t.ticks() * phase_step(i, t.period_ns()), T(0)) + phase_rad(i)
                              : w * t.seconds() + phase_rad(i);
      if (!(arg == arg_of_sc)) {
        sc = sin_cos(arg);
        arg_of_sc = arg;
      }
      const T s = sc.sin;
      const T c = sc.cos;
      d.q_rad(i) = offset_rad(i) + a * s;
      d.dq_rad_s(i) = a * w * c;
      d.ddq_rad_s2(i) = -a * w * w * s;
      d.d3q_rad_s3(i) = -a * w * w * w * c;
      d.d4q_rad_s4(i) = a * w * w * w * w * s;
    }
    return d;
  }

  // Joint i's phase step for period_ns, computed once per frequency and period (on the M4F the
  // integer product costs about 100 instructions; measured by the fj-reference-cost image).
  std::uint64_t phase_step(int i, std::uint32_t period_ns) const {
    const auto k = static_cast<std::size_t>(i);
    if (period_ns != step_period_ns_[k] || !(frequency_rad_s(i) == step_w_[k])) {
      step_q64_[k] = phase_step_q64(frequency_rad_s(i), period_ns);
      step_w_[k] = frequency_rad_s(i);
      step_period_ns_[k] = period_ns;
    }
    return step_q64_[k];
  }
  // The cache of phase_step (public only so that the struct stays an aggregate).
  mutable std::array<T, static_cast<std::size_t>(N)> step_w_{};
  mutable std::array<std::uint32_t, static_cast<std::size_t>(N)> step_period_ns_{};
  mutable std::array<std::uint64_t, static_cast<std::size_t>(N)> step_q64_{};
};

}  // namespace fj
