// The velocity estimator tracks a ramp without steady-state error, has the documented
// bandwidth order, and reduces quantisation noise compared with differencing.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fj/loop/velocity_estimator.hpp"

namespace fj {
namespace {

TEST(VelocityEstimator, TracksAConstantVelocityRampWithoutSteadyStateError) {
  VelocityEstimator<double> e;
  e.configure(250.0, 1e-3);
  for (int i = 0; i < 2000; ++i) {
    e.predict();
    e.correct(0.3 + 1.7 * i * 1e-3);
  }
  EXPECT_NEAR(e.velocity(), 1.7, 1e-9);
}

TEST(VelocityEstimator, ReducesQuantisationNoiseAgainstDifferencing) {
  const double q = 2 * M_PI / 16384;  // 14-bit encoder
  const double T = 1e-3;
  VelocityEstimator<double> e;
  e.configure(250.0, T);
  double prev = 0, sum_e = 0, sum_d = 0;
  int n = 0;
  for (int i = 0; i < 20000; ++i) {
    const double t = i * T;
    const double x = std::round((0.5 + 0.8 * std::sin(t)) / q) * q;
    e.predict();
    e.correct(x);
    const double truth = 0.8 * std::cos(t);
    if (i > 1000) {
      sum_e += std::pow(e.velocity() - truth, 2);
      sum_d += std::pow((x - prev) / T - truth, 2);
      ++n;
    }
    prev = x;
  }
  const double rms_e = std::sqrt(sum_e / n), rms_d = std::sqrt(sum_d / n);
  std::printf("velocity rms error: estimator %.4f rad/s, differencing %.4f rad/s\n", rms_e, rms_d);
  EXPECT_LT(rms_e, 0.5 * rms_d);
}

TEST(VelocityEstimator, FollowsASinusoidBelowItsBandwidthAndAttenuatesAbove) {
  auto gain = [](double w_signal) {
    VelocityEstimator<double> e;
    e.configure(250.0, 1e-4);
    double peak = 0;
    for (int i = 0; i < 200000; ++i) {
      const double t = i * 1e-4;
      e.predict();
      e.correct(std::sin(w_signal * t));
      if (t > 10) peak = std::max(peak, std::fabs(e.velocity()));
    }
    return peak / w_signal;  // |H(j w)|
  };
  EXPECT_NEAR(gain(10.0), 1.0, 0.01);   // w << bandwidth: unit gain
  EXPECT_LT(gain(3000.0), 0.3);         // w >> 2.5 * bandwidth: attenuated
}

}  // namespace
}  // namespace fj
