// Invalid gains, periods and inputs give a clear error code and a safe (zero-torque) command.
#include <gtest/gtest.h>

#include <cmath>

#include "fj/control/adaptive_controller.hpp"
#include "fj/control/nonadaptive_controller.hpp"
#include "fj/model/two_link_planar_arm.hpp"

namespace fj {
namespace {

using Arm = TwoLinkPlanarArm<double>;
using Gains = TrackingGains<double, 2>;

NonadaptiveController<Arm> make(const Gains& g, double period_s = 1e-3) {
  return NonadaptiveController<Arm>(Arm::from_physical({}), paper_trajectory<double>(), g, period_s);
}

JointMeasurement<double, 2> some_measurement() {
  JointMeasurement<double, 2> y;
  y.ql_rad << 1.1, 1.1;
  y.qm_rad << 1.15, 1.12;
  return y;
}

struct BadGainCase {
  const char* name;
  void (*mutate)(Gains&);
  ConfigError error;
  const char* field;
};

class InvalidGains : public ::testing::TestWithParam<BadGainCase> {};

TEST_P(InvalidGains, AreRejectedWithTheFieldAndNeverCommandTorque) {
  Gains g;
  GetParam().mutate(g);
  auto c = make(g);
  EXPECT_EQ(c.config_status().error, GetParam().error);
  EXPECT_STREQ(c.config_status().field, GetParam().field);
  const auto cmd = c.step(some_measurement(), 0.0);
  EXPECT_EQ(cmd.fault, StepFault::kInvalidConfig);
  EXPECT_TRUE(cmd.tau_Nm.isZero(0));
}

INSTANTIATE_TEST_SUITE_P(
    Controller, InvalidGains,
    ::testing::Values(
        BadGainCase{"IndefiniteKm", [](Gains& g) { g.K_m(1, 1) = -1; },
                    ConfigError::kNotPositiveDefinite, "gains.K_m"},
        BadGainCase{"AsymmetricKl", [](Gains& g) { g.K_l(0, 1) = 3; },
                    ConfigError::kNotPositiveDefinite, "gains.K_l"},
        BadGainCase{"SingularLambdaL", [](Gains& g) { g.Lambda_l.setZero(); },
                    ConfigError::kNotPositiveDefinite, "gains.Lambda_l"},
        BadGainCase{"NanLambdaM", [](Gains& g) { g.Lambda_m(0, 0) = std::nan(""); },
                    ConfigError::kNonFinite, "gains.Lambda_m"},
        BadGainCase{"ZeroEpsilon", [](Gains& g) { g.epsilon = 0; }, ConfigError::kNotPositive,
                    "gains.epsilon"},
        BadGainCase{"NegativeEpsilon", [](Gains& g) { g.epsilon = -0.5; },
                    ConfigError::kNotPositive, "gains.epsilon"},
        BadGainCase{"ZeroDelta", [](Gains& g) { g.delta = 0; }, ConfigError::kZero, "gains.delta"},
        BadGainCase{"InfiniteK0", [](Gains& g) { g.k0 = INFINITY; }, ConfigError::kNonFinite,
                    "gains.k0"}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(Controller, NonPositiveOrNonFinitePeriodIsRejected) {
  for (double p : {0.0, -1e-3, std::nan("")}) {
    auto c = make(Gains{}, p);
    EXPECT_FALSE(c.config_status().ok());
    EXPECT_STREQ(c.config_status().field, "control.period_s");
  }
}

TEST(Controller, AdaptiveRejectsInvalidAdaptationGainsAndEstimates) {
  AdaptationGains<double, 2, 5> a;
  a.Gamma_theta(4, 4) = 0;
  AdaptiveController<Arm> c(paper_trajectory<double>(), Gains{}, a, {}, 1e-3);
  EXPECT_EQ(c.config_status().error, ConfigError::kNotPositiveDefinite);
  EXPECT_STREQ(c.config_status().field, "gains.Gamma_theta");
  a = {};
  a.r = -150;
  AdaptiveController<Arm> c2(paper_trajectory<double>(), Gains{}, a, {}, 1e-3);
  EXPECT_STREQ(c2.config_status().field, "gains.r");
  InitialEstimates<double, 2, 5> e;
  e.K_hat(0) = std::nan("");
  AdaptiveController<Arm> c3(paper_trajectory<double>(), Gains{}, {}, e, 1e-3);
  EXPECT_STREQ(c3.config_status().field, "estimates.K_hat0");
  EXPECT_EQ(c3.step(some_measurement(), 0).fault, StepFault::kInvalidConfig);
}

TEST(Controller, NonFiniteMeasurementIsRejectedAndLeavesTheStateUntouched) {
  auto c = make(Gains{});
  ASSERT_TRUE(c.config_status().ok());
  ASSERT_EQ(c.step(some_measurement(), 0.0).fault, StepFault::kNone);
  const double k = c.k_status().k;
  auto y = some_measurement();
  y.dqm_rad_s(1) = std::nan("");
  const auto cmd = c.step(y, 0.001);
  EXPECT_EQ(cmd.fault, StepFault::kNonFiniteMeasurement);
  EXPECT_TRUE(cmd.tau_Nm.isZero(0));
  EXPECT_EQ(c.k_status().k, k);
  EXPECT_EQ(c.step(some_measurement(), INFINITY).fault, StepFault::kNonFiniteMeasurement);
}

TEST(Controller, NonFiniteModelParametersAreRejected) {
  Arm arm = Arm::from_physical({});
  arm.theta(2) = INFINITY;
  NonadaptiveController<Arm> c(arm, paper_trajectory<double>(), Gains{}, 1e-3);
  EXPECT_STREQ(c.config_status().field, "model.theta");
}

}  // namespace
}  // namespace fj
