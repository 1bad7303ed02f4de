// fj-sweep's friction axis: the trials multiply by its levels, a zero level leaves the sweep as
// it was (same trials, same draws), and a trial's scenario and row carry its friction. On the
// firmware path (1 s, passivity_based on the paper's trajectory, exact model), motor Coulomb
// friction raises the settled error and the feed-forward brings it back down.
#include <gtest/gtest.h>

#include "fj/sim/sweep.hpp"

namespace fj::sim {
// Named: the test files of a target build as one translation unit (CMake unity build).
namespace sweep_friction_test {

SweepConfig small() {
  SweepConfig cfg;
  cfg.controllers = {"passivity_based"};
  cfg.trajectories = {"paper"};
  cfg.mismatch_levels = {0.0};
  cfg.trials_per_cell = 1;
  cfg.duration_s = 1.0;
  cfg.settle_s = 0.5;
  cfg.counts_per_rev_choices = {1048576};
  cfg.latency_us_choices = {0};
  cfg.drop_probability_choices = {0};
  return cfg;
}

TEST(SweepFriction, TheAxisMultipliesTheTrialsAndItsZeroLevelChangesNothing) {
  SweepConfig cfg = small();
  cfg.controllers = {"singular_perturbation", "motor_pd"};
  cfg.mismatch_levels = {0.1, 0.3};
  cfg.trials_per_cell = 2;
  const auto plain = make_trials(cfg);
  cfg.motor_coulomb_Nm_levels = {0.0, 0.2};
  cfg.friction_compensation = true;
  const auto with_axis = make_trials(cfg);
  ASSERT_EQ(with_axis.size(), 2 * plain.size());
  // Controller, trajectory, level, friction, repetition: friction 0 first within each level.
  EXPECT_EQ(with_axis[0].motor_coulomb_Nm, 0.0);
  EXPECT_EQ(with_axis[2].motor_coulomb_Nm, 0.2);
  EXPECT_EQ(with_axis[2].mismatch_level, with_axis[0].mismatch_level);
  // A zero level: the draws of the sweep without the axis (same index, same seed).
  cfg.motor_coulomb_Nm_levels = {0.0};
  const auto zero = make_trials(cfg);
  ASSERT_EQ(zero.size(), plain.size());
  for (std::size_t i = 0; i < zero.size(); ++i) {
    EXPECT_EQ(zero[i].theta_scale, plain[i].theta_scale);
    EXPECT_EQ(zero[i].bus_latency_us, plain[i].bus_latency_us);
    EXPECT_EQ(zero[i].friction_compensation_scale, 0.0);
  }
  for (const auto& t : with_axis)
    if (t.motor_coulomb_Nm > 0) {
      EXPECT_GE(t.friction_compensation_scale, 1 - t.mismatch_level);
      EXPECT_LE(t.friction_compensation_scale, 1 + t.mismatch_level);
      const Scenario sc = trial_scenario(cfg, t);
      EXPECT_EQ(sc.plant.motor_coulomb_Nm, (std::vector<double>{0.2, 0.2}));
      ASSERT_TRUE(sc.controller.friction_compensation.enabled);
      EXPECT_DOUBLE_EQ(sc.controller.friction_compensation.motor_coulomb_Nm[1], 0.2 * t.friction_compensation_scale);
    }
}

TEST(SweepFriction, FrictionRaisesTheErrorAndTheFeedForwardLowersItAgain) {
  SweepConfig cfg = small();
  cfg.motor_coulomb_Nm_levels = {0.0, 0.19};
  const auto trials = make_trials(cfg);
  ASSERT_EQ(trials.size(), 2u);
  const auto none = run_trial(cfg, trials[0]);
  const auto friction = run_trial(cfg, trials[1]);
  cfg.friction_compensation = true;
  const auto compensated_trials = make_trials(cfg);
  ASSERT_EQ(compensated_trials[1].friction_compensation_scale, 1.0);  // level 0: the exact model
  const auto compensated = run_trial(cfg, compensated_trials[1]);
  EXPECT_EQ(friction.at("motor_coulomb_Nm").get<double>(), 0.19);
  const double e0 = none.at("rms_error_rad").get<double>();
  const double e1 = friction.at("rms_error_rad").get<double>();
  const double e2 = compensated.at("rms_error_rad").get<double>();
  std::printf("firmware path, 1 s: settled rms %.3g rad without friction, %.3g with, %.3g compensated\n", e0, e1,
              e2);
  EXPECT_FALSE(friction.at("failed").get<bool>());
  EXPECT_GT(e1, 10 * e0);
  EXPECT_LT(e2, 0.2 * e1);
}

}  // namespace sweep_friction_test
}  // namespace fj::sim
