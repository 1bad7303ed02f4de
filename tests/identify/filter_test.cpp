// The zero-phase low-pass and the differentiation fj-identify uses.
#include <cmath>

#include <gtest/gtest.h>

#include "fj/sim/identify/filter.hpp"

namespace {

using fj::sim::identify::ZeroPhaseLowpass;

Eigen::MatrixXd sine(Eigen::Index n, double dt, double f_hz) {
  Eigen::MatrixXd x(n, 1);
  for (Eigen::Index k = 0; k < n; ++k) x(k, 0) = std::sin(2 * M_PI * f_hz * double(k) * dt);
  return x;
}

TEST(ZeroPhaseLowpass, PassesASineFarBelowTheCutoffWithoutPhaseAndHalvesOneAtIt) {
  const double dt = 1e-3;
  const ZeroPhaseLowpass lp{10.0, 1.0 / dt};
  const Eigen::Index n = 4000, e = lp.edge_samples();
  const Eigen::MatrixXd slow = sine(n, dt, 0.5), y_slow = lp.apply(slow);
  // Forward-backward Butterworth: |H|^2 = 1 / (1 + (f/fc)^4) = 0.99994 at f = fc / 20.
  EXPECT_LT((y_slow - slow).middleRows(e, n - 2 * e).cwiseAbs().maxCoeff(), 1e-4);
  const Eigen::MatrixXd at = sine(n, dt, 10.0), y_at = lp.apply(at);
  // At the cut-off each pass gives 1/sqrt(2) (the bilinear transform is pre-warped), and zero
  // phase: y = x / 2 sample by sample.
  EXPECT_LT((y_at - 0.5 * at).middleRows(e, n - 2 * e).cwiseAbs().maxCoeff(), 2e-3);
}

TEST(Differentiation, CentralDifferencesOfASineMatchItsDerivativesToTheirTruncationError) {
  const double dt = 1e-3, w = 2 * M_PI * 2.0;
  const Eigen::MatrixXd x = sine(1000, dt, 2.0);
  const Eigen::MatrixXd v = fj::sim::identify::first_derivative(x, dt);
  const Eigen::MatrixXd a = fj::sim::identify::second_derivative(x, dt);
  double ev = 0, ea = 0;
  for (Eigen::Index k = 1; k < 999; ++k) {
    const double t = double(k) * dt;
    ev = std::max(ev, std::abs(v(k, 0) - w * std::cos(w * t)));
    ea = std::max(ea, std::abs(a(k, 0) + w * w * std::sin(w * t)));
  }
  // Truncation: w^3 dt^2 / 6 = 3.3e-4 and w^4 dt^2 / 12 = 2.1e-3.
  EXPECT_LT(ev, 3.4e-4);
  EXPECT_LT(ea, 2.2e-3);
}

}  // namespace
