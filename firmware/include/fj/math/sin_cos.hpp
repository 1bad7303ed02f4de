#pragma once
// sin and cos of one angle together. double: the C library's. float: a short polynomial kernel,
// because on the Cortex-M4F newlib's sinf and cosf were a quarter of the adaptive tick (1017 of
// 4056 instructions; tests/pil/profile_tick.py on fj-pil-paper-case2, docs/benchmarks.md), and
// each call reduces its argument again.
//
// The float kernel, for |x| <= kSinCosKernelLimit_rad (beyond it, and for NaN or inf, it calls
// the C library):
//   k = round(x 2/pi), r = x - k pi/2 in three steps (Cody & Waite: pi/2 = C1 + C2 + C3 with C1
//   and C2 of 12 significant bits, so k C1 and k C2 are exact for |k| < 2^12), |r| <= pi/4;
//   sin r = r + r^3 (S1 + S2 r^2 + S3 r^4), cos r = 1 - r^2/2 + r^4 (K1 + K2 r^2 + K3 r^4);
//   the quadrant k mod 4 swaps and negates.
// The coefficients are a near-minimax fit on [0, pi/4] (tools/derive_sin_cos.py): relative error
// of the sin polynomial 3.6e-9, absolute error of the cos one 9.5e-11, both far below float's
// rounding (6e-8). tests/unit/sin_cos_test.cpp measures the whole kernel against double's sin
// and cos.
#include <cmath>

namespace fj {

template <class T>
struct SinCos {
  T sin;
  T cos;
};

inline SinCos<double> sin_cos(double x) { return {std::sin(x), std::cos(x)}; }

// k C1 stays exact while |k| < 2^12, i.e. |x| < 6434 rad; kept well inside.
inline constexpr float kSinCosKernelLimit_rad = 4096.0F;

inline SinCos<float> sin_cos(float x) {
  if (!(std::fabs(x) <= kSinCosKernelLimit_rad)) return {std::sin(x), std::cos(x)};
  constexpr float kTwoOverPi = 0.636619746685028F;
  constexpr float kC1 = 1.5703125F;
  constexpr float kC2 = 4.837512969970703e-4F;
  constexpr float kC3 = 7.549790126404332e-8F;
  const int k = static_cast<int>(x * kTwoOverPi + (x >= 0.0F ? 0.5F : -0.5F));
  const float kf = static_cast<float>(k);
  const float r = ((x - kf * kC1) - kf * kC2) - kf * kC3;
  const float r2 = r * r;
  const float s = r + r * r2 * (-0.16666655242443085F + r2 * (0.008332177996635437F + r2 * -0.0001951729936990887F));
  const float c = 1.0F - 0.5F * r2 +
                  r2 * r2 * (0.04166664555668831F + r2 * (-0.001388736767694354F + r2 * 2.4438451873720624e-05F));
  switch (k & 3) {
    case 0: return {s, c};
    case 1: return {c, -s};
    case 2: return {-s, -c};
    default: return {-c, s};
  }
}

}  // namespace fj
