// Jets give exact derivatives; W_d, W_d', W_d'' from jets agree with finite differences of W_d
// along the trajectory, and so do (W_d theta)' and (W_d theta)''. A constant operand gives what
// the same constant promoted to a jet gives.
#include <gtest/gtest.h>

#include <type_traits>

#include "fj/control/desired_regressor.hpp"
#include "fj/model/one_link_arm.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/trajectory/desired_trajectory.hpp"

namespace fj {
namespace {

TEST(Jet, ProductSinCosAndDivisionHaveExactDerivatives) {
  using J = Jet<double, 2>;
  const double t = 0.3;
  const J x = J::from_derivatives(t * t, 2 * t, 2.0);  // x(t) = t^2
  const J y = sin(x) * cos(x) / (J(2.0) + x);
  // f(t) = sin(t^2) cos(t^2) / (2 + t^2); derivatives by central differences of f.
  auto f = [](double s) { return std::sin(s * s) * std::cos(s * s) / (2 + s * s); };
  const double h = 1e-4;
  EXPECT_NEAR(y.derivative(0), f(t), 1e-15);
  EXPECT_NEAR(y.derivative(1), (f(t + h) - f(t - h)) / (2 * h), 1e-8);
  EXPECT_NEAR(y.derivative(2), (f(t + h) - 2 * f(t) + f(t - h)) / (h * h), 1e-5);
}

// The constant-operand operators equal the same operation with the constant promoted to a jet
// (whose higher coefficients are zero), coefficient for coefficient, and are the ones chosen.
TEST(Jet, ConstantOperandsEqualPromotedConstants) {
  using J = Jet<double, 2>;
  const J x = J::from_derivatives(0.7, -1.3, 2.9);
  const double k = -2.25;
  EXPECT_EQ(x * k, x * J(k));
  EXPECT_EQ(k * x, J(k) * x);
  EXPECT_EQ(x + k, x + J(k));
  EXPECT_EQ(k + x, J(k) + x);
  EXPECT_EQ(x - k, x - J(k));
  EXPECT_EQ(k - x, J(k) - x);
  static_assert(std::is_same_v<decltype(x * k), J> && std::is_same_v<decltype(k - x), J>);
  using F = Jet<float, 1>;
  F y;
  y.c = {1.5f, -0.25f};
  EXPECT_EQ(y * 3.0f, y * F(3.0f));
  EXPECT_EQ(2.0f - y, F(2.0f) - y);
}

template <class Model>
void check_desired_regressor(const Model& m, const DesiredTrajectory<double, Model::kDof>& d) {
  const double h = 1e-4;
  for (double t = 0.1; t < 6.3; t += 0.37) {
    const auto w = desired_regressor(m, d.sample(t));
    const auto wp = desired_regressor(m, d.sample(t + h));
    const auto wm = desired_regressor(m, d.sample(t - h));
    const auto s = d.sample(t);
    // W_d is the regressor at the desired state.
    EXPECT_LT((w.W_d - m.regressor(s.q_rad, s.dq_rad_s, s.dq_rad_s, s.ddq_rad_s2)).norm(), 1e-13);
    const auto fd1 = ((wp.W_d - wm.W_d) / (2 * h)).eval();
    const auto fd2 = ((wp.W_d - 2 * w.W_d + wm.W_d) / (h * h)).eval();
    EXPECT_LT((fd1 - w.dW_d).cwiseAbs().maxCoeff(), 1e-6 * (1 + w.dW_d.norm())) << "t=" << t;
    EXPECT_LT((fd2 - w.ddW_d).cwiseAbs().maxCoeff(), 1e-4 * (1 + w.ddW_d.norm())) << "t=" << t;
    // The quantities the law uses: (W_d theta)' and (W_d theta)''.
    const auto fd1t = ((wp.W_d - wm.W_d) * m.theta / (2 * h)).eval();
    EXPECT_LT((fd1t - w.dW_d * m.theta).norm(), 1e-6 * (1 + (w.dW_d * m.theta).norm()));
    const auto fd2t = ((wp.W_d - 2 * w.W_d + wm.W_d) * m.theta / (h * h)).eval();
    EXPECT_LT((fd2t - w.ddW_d * m.theta).norm(), 1e-4 * (1 + (w.ddW_d * m.theta).norm()));
  }
}

TEST(DesiredRegressor, TwoLinkDerivativesAgreeWithFiniteDifferences) {
  check_desired_regressor(TwoLinkPlanarArm<double>::from_physical({}), paper_trajectory<double>());
  DesiredTrajectory<double, 2> p2p;
  p2p.kind = TrajectoryKind::kRestToRest;
  p2p.rest_to_rest.start_rad << 0.2, 0.1;
  p2p.rest_to_rest.goal_rad << 1.2, 1.5;
  p2p.rest_to_rest.duration_s = 7.0;
  check_desired_regressor(TwoLinkPlanarArm<double>::from_physical({}), p2p);
}

TEST(DesiredRegressor, OneLinkDerivativesAgreeWithFiniteDifferences) {
  DesiredTrajectory<double, 1> d;
  d.sinusoid.offset_rad << 0.5;
  d.sinusoid.amplitude_rad << 0.8;
  d.sinusoid.frequency_rad_s << 1.7;
  check_desired_regressor(OneLinkArm<double>::from_physical({}), d);
}

}  // namespace
}  // namespace fj
