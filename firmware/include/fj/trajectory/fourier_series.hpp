#pragma once
// A finite Fourier series per joint (Swevers et al. 1997, the identification excitation):
//   q_i(t) = q0_i + sum_{l=1..L} a_il/(l w) sin(l w t) - b_il/(l w) cos(l w t),  w = 2 pi / period_s,
// so dq_i = sum a_il cos(l w t) + b_il sin(l w t): a and b are velocity amplitudes [rad/s]. All
// joints share the fundamental; L = harmonics <= kMaxHarmonics (fixed storage, no heap).
// Periodic with period_s; fj-excite chooses coefficients that start and end each period at rest
// (sum_l a_il = 0, sum_l l b_il = 0: dq = ddq = 0 at t = 0) at q(0) = q0 (sum_l b_il / l = 0).
// Phase: at an exact run time the fundamental's phase is a wrapped 64-bit fraction of a cycle,
// ticks times the step 2^64 tick_ns / period_ns (period_s in whole nanoseconds, so a float and a
// double series of the same period_s, 10 s say, are the same function of the ticks), and harmonic
// l's is l times it, wrapped in integers too: every argument of sin stays in [-pi, pi) at any run
// length (float on the M4F holds for days, tests/unit/fourier_series_test.cpp). At a time in
// seconds t is first reduced modulo the period.
#include <array>
#include <cmath>
#include <cstdint>

#include "fj/config_status.hpp"
#include "fj/math/checks.hpp"
#include "fj/math/sin_cos.hpp"
#include "fj/trajectory/run_time.hpp"
#include "fj/trajectory/trajectory_sample.hpp"

namespace fj {

// The storage bound: harmonic 8 of a 10 s period is 5 rad/s, more than fj-excite's default
// (5 harmonics); 2 x N x 8 coefficients (448 bytes of float for 7 joints).
inline constexpr int kFourierMaxHarmonics = 8;

// floor(2^64 (tick_ns mod cycle_ns) / cycle_ns + 1/2), wrapped: the fraction of a cycle of
// cycle_ns one tick advances (2^64 = one cycle), by binary long division (no 128-bit integer on a
// 32-bit target). 0 < cycle_ns < 2^63. Error at most half a unit per tick: 1e10 ticks (116 days
// at 1 kHz) drift by 2.7e-10 of a cycle.
inline std::uint64_t cycle_step_q64(std::uint64_t cycle_ns, std::uint32_t tick_ns) {
  if (cycle_ns == 0 || cycle_ns >= (std::uint64_t{1} << 63)) return 0;
  std::uint64_t r = tick_ns % cycle_ns;
  std::uint64_t q = 0;
  for (int bit = 0; bit < 65; ++bit) {  // 64 fraction bits and one rounding bit
    r <<= 1;
    const bool one = r >= cycle_ns;
    if (one) r -= cycle_ns;
    if (bit < 64) {
      q = (q << 1) | (one ? 1u : 0u);
    } else if (one) {
      ++q;
    }
  }
  return q;
}

template <class T, int N, int H = kFourierMaxHarmonics>
struct FourierSeries {
  static_assert(H >= 1, "at least one harmonic");
  static constexpr int kMaxHarmonics = H;
  T period_s = T(1);
  int harmonics = 1;  // L, in [1, H]; columns >= L are ignored
  Vec<T, N> q0_rad = Vec<T, N>::Zero();
  Mat<T, N, H> a_rad_s = Mat<T, N, H>::Zero();
  Mat<T, N, H> b_rad_s = Mat<T, N, H>::Zero();

  T fundamental_rad_s() const { return T(6.283185307179586) / period_s; }

  ConfigStatus validate() const {
    if (!std::isfinite(period_s) || !(period_s > T(0))) return {ConfigError::kNotPositive, "trajectory.period_s"};
    if (!(period_s < T(1e9))) return {ConfigError::kOutOfRange, "trajectory.period_s (above 1e9 s)"};
    if (harmonics < 1 || harmonics > H) return {ConfigError::kOutOfRange, "trajectory.a (harmonics out of range)"};
    return first_error({check_finite(q0_rad, "trajectory.q0_rad"), check_finite(a_rad_s, "trajectory.a"),
                        check_finite(b_rad_s, "trajectory.b")});
  }

  TrajectorySample<T, N> sample(const RunTime<T>& t) const {
    const T w = fundamental_rad_s();
    // sin and cos of each harmonic's angle, shared by the joints.
    std::array<SinCos<T>, static_cast<std::size_t>(H)> sc{};
    if (t.exact()) {
      const std::uint64_t f1 = t.ticks() * phase_step(t.period_ns());
      for (int l = 1; l <= harmonics; ++l)
        sc[static_cast<std::size_t>(l - 1)] = sin_cos(phase_angle_rad(static_cast<std::uint64_t>(l) * f1, T(0)));
    } else {
      using std::floor;
      const T cycles = t.seconds() / period_s;
      const T frac = cycles - floor(cycles);  // in [0, 1)
      for (int l = 1; l <= harmonics; ++l) {
        const T lf = T(static_cast<float>(l)) * frac;
        sc[static_cast<std::size_t>(l - 1)] = sin_cos(T(6.283185307179586) * (lf - floor(lf + T(0.5))));
      }
    }
    TrajectorySample<T, N> d;
    for (int i = 0; i < N; ++i) {
      T q = q0_rad(i), dq = T(0), ddq = T(0), d3 = T(0), d4 = T(0);
      for (int l = 1; l <= harmonics; ++l) {
        const std::size_t k = static_cast<std::size_t>(l - 1);
        const T lw = T(static_cast<float>(l)) * w;
        const T a = a_rad_s(i, l - 1);
        const T b = b_rad_s(i, l - 1);
        const T s = sc[k].sin;
        const T c = sc[k].cos;
        const T v = a * c + b * s;   // this harmonic's velocity
        const T u = a * s - b * c;   // its position times l w
        q += u / lw;
        dq += v;
        ddq -= lw * u;
        d3 -= lw * lw * v;
        d4 += lw * lw * lw * u;
      }
      d.q_rad(i) = q;
      d.dq_rad_s(i) = dq;
      d.ddq_rad_s2(i) = ddq;
      d.d3q_rad_s3(i) = d3;
      d.d4q_rad_s4(i) = d4;
    }
    return d;
  }

  // The fundamental's phase step for a loop period of period_ns, computed once per pair of
  // periods (64 shift-and-subtract steps).
  std::uint64_t phase_step(std::uint32_t period_ns) const {
    if (period_ns != step_period_ns_ || !(period_s == step_cycle_s_)) {
      // Whole seconds and nanoseconds apart: a float or double to 64-bit integer conversion is
      // a soft-double library call on the M4F (libgcc's __aeabi_f2ulz), a 32-bit one is not.
      std::uint64_t cycle_ns = 0;
      if (period_s > T(0) && period_s < T(1e9)) {
        const auto whole_s = static_cast<std::uint32_t>(period_s);
        const auto frac_ns = static_cast<std::uint32_t>((period_s - static_cast<T>(whole_s)) * T(1e9) + T(0.5));
        cycle_ns = std::uint64_t{whole_s} * 1000000000u + frac_ns;
      }
      step_q64_ = cycle_step_q64(cycle_ns, period_ns);
      step_cycle_s_ = period_s;
      step_period_ns_ = period_ns;
    }
    return step_q64_;
  }
  // The cache of phase_step (public only so that the struct stays an aggregate).
  mutable T step_cycle_s_{};
  mutable std::uint32_t step_period_ns_{};
  mutable std::uint64_t step_q64_{};
};

}  // namespace fj
