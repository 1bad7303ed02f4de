// The k integrator: energy form keeps k^2/2 exact, applies the paper's k = 0 rule, and reports.
#include <gtest/gtest.h>

#include "fj/control/k_state.hpp"

namespace fj {
namespace {

TEST(KState, EnergyFormChangesHalfKSquaredByExactlyPeriodTimesRate) {
  KState<double> k;
  k.reset(2.0);
  k.integrate(-0.5, 1.0, 1e-3, KIntegration::kEnergy);
  EXPECT_NEAR(0.5 * k.k() * k.k(), 2.0 - 0.5e-3, 1e-15);
  EXPECT_GT(k.k(), 0.0);
  k.reset(-2.0);
  k.integrate(+3.0, 1.0, 1e-3, KIntegration::kEnergy);
  EXPECT_LT(k.k(), 0.0);  // the sign is kept
  EXPECT_NEAR(0.5 * k.k() * k.k(), 2.0 + 3e-3, 1e-15);
}

TEST(KState, ReachingZeroFiresThePaperRuleCountsItAndRecordsTheDeficit) {
  KState<double> k;
  k.reset(0.01);  // k^2/2 = 5e-5
  k.integrate(-1.0, 2.0, 1e-3, KIntegration::kEnergy);  // demands 1e-3 > 5e-5
  EXPECT_DOUBLE_EQ(k.k(), 2.0 * 1e-3);                  // k' = delta for one period
  EXPECT_EQ(k.status().zero_events, 1u);
  EXPECT_NEAR(k.status().energy_deficit, 1e-3 - 5e-5, 1e-15);
  EXPECT_LE(k.status().min_abs_k, 2e-3);
}

TEST(KState, ExactlyZeroUsesDeltaInBothForms) {
  for (auto m : {KIntegration::kEnergy, KIntegration::kEuler}) {
    KState<double> k;
    k.reset(0.0);
    k.integrate(123.0, -0.5, 1e-3, m);
    EXPECT_DOUBLE_EQ(k.k(), -0.5e-3);
    EXPECT_EQ(k.status().zero_events, 1u);
  }
}

TEST(KState, NaiveEulerJumpsAcrossZeroWhereTheEnergyFormStops) {
  KState<double> euler, energy;
  euler.reset(0.01);
  energy.reset(0.01);
  euler.integrate(-1.0, 1.0, 1e-3, KIntegration::kEuler);
  energy.integrate(-1.0, 1.0, 1e-3, KIntegration::kEnergy);
  EXPECT_NEAR(euler.k(), 0.01 - 1e-3 / 0.01, 1e-15);  // = -0.09: crossed zero, no event seen
  EXPECT_EQ(euler.status().zero_events, 0u);
  EXPECT_EQ(energy.status().zero_events, 1u);
}

}  // namespace
}  // namespace fj
