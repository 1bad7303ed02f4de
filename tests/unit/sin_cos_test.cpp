// The float sin/cos kernel (fj/math/sin_cos.hpp) against double's sin and cos: within a few
// float roundings over the kernel's whole range, exact signs and quadrants at the multiples of
// pi/2, sin's relative accuracy near zero, and the C library's answer beyond the kernel's limit
// and for NaN and inf.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "fj/math/sin_cos.hpp"

namespace fj {
namespace {

// Largest |kernel - exact| over a uniform grid of n + 1 floats on [lo, hi].
struct KernelError {
  double max_abs = 0;
  double at = 0;
};

KernelError kernel_error(float lo, float hi, int n) {
  KernelError e;
  for (int i = 0; i <= n; ++i) {
    const float x = lo + (hi - lo) * static_cast<float>(i) / static_cast<float>(n);
    const SinCos<float> v = sin_cos(x);
    const double xd = x;
    const double err = std::fmax(std::fabs(double{v.sin} - std::sin(xd)), std::fabs(double{v.cos} - std::cos(xd)));
    if (err > e.max_abs) e = {err, xd};
  }
  return e;
}

// Float's spacing at 1 is 1.19e-7; the kernel's result is a few roundings of values <= 1, plus
// the reduction's error k * 2^-24 * |C3| (at most 2.3e-11 at the limit).
constexpr double kAbsTolerance = 2.5e-7;

TEST(SinCosFloat, MatchesDoubleNearTheOrigin) {
  const KernelError e = kernel_error(-7.0F, 7.0F, 200001);
  EXPECT_LT(e.max_abs, kAbsTolerance) << "at x = " << e.at;
}

TEST(SinCosFloat, MatchesDoubleUpToTheKernelLimit) {
  const KernelError e = kernel_error(-kSinCosKernelLimit_rad, kSinCosKernelLimit_rad, 400001);
  EXPECT_LT(e.max_abs, kAbsTolerance) << "at x = " << e.at;
}

TEST(SinCosFloat, SinIsRelativelyAccurateNearZero) {
  for (const float x : {1e-30F, -3e-12F, 1e-6F, -2.5e-4F, 0.01F}) {
    const double exact = std::sin(static_cast<double>(x));
    EXPECT_LE(std::fabs(double{sin_cos(x).sin} - exact), 2 * std::fabs(exact) * 6e-8) << x;
    EXPECT_NEAR(double{sin_cos(x).cos}, std::cos(static_cast<double>(x)), 6e-8) << x;
  }
  EXPECT_EQ(sin_cos(0.0F).sin, 0.0F);
  EXPECT_EQ(sin_cos(0.0F).cos, 1.0F);
}

TEST(SinCosFloat, QuadrantsAtMultiplesOfHalfPi) {
  const double half_pi = std::acos(-1.0) / 2;
  for (int k = -9; k <= 9; ++k) {
    const auto x = static_cast<float>(k * half_pi);
    const SinCos<float> v = sin_cos(x);
    EXPECT_NEAR(double{v.sin}, std::sin(static_cast<double>(x)), kAbsTolerance) << k;
    EXPECT_NEAR(double{v.cos}, std::cos(static_cast<double>(x)), kAbsTolerance) << k;
  }
}

TEST(SinCosFloat, BeyondTheLimitAndNonFiniteGoToTheLibrary) {
  for (const float x : {5000.0F, -1e6F, 3e30F}) {
    EXPECT_EQ(sin_cos(x).sin, std::sin(x)) << x;
    EXPECT_EQ(sin_cos(x).cos, std::cos(x)) << x;
  }
  for (const float x : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                        -std::numeric_limits<float>::infinity()}) {
    EXPECT_TRUE(std::isnan(sin_cos(x).sin)) << x;
    EXPECT_TRUE(std::isnan(sin_cos(x).cos)) << x;
  }
}

TEST(SinCosDouble, IsTheLibrarys) {
  for (const double x : {-3.7, 0.0, 1e-9, 2.2, 1e5}) {
    EXPECT_EQ(sin_cos(x).sin, std::sin(x));
    EXPECT_EQ(sin_cos(x).cos, std::cos(x));
  }
}

}  // namespace
}  // namespace fj
