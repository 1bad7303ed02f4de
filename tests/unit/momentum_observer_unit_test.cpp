// The momentum observer's contract without a closed loop (fj/observer/momentum_observer.hpp):
// options validated, a bad sample refused with the state kept, the residual exactly zero for a
// free arm at rest in static equilibrium, levels and joint from the thresholds, no heap in
// update() in float and double on the two-link arm and the iiwa; and the scenario key
// external_torques: parsed, bad values refused with the key named, round-tripped.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "alloc_trap.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/observer/momentum_observer.hpp"
#include "fj/robots/lbr_iiwa14.hpp"
#include "fj/sim/external_torques.hpp"
#include "fj/sim/scenario.hpp"

namespace fj {
namespace momentum_observer_unit_test {

using Arm = TwoLinkPlanarArm<double>;

JointMeasurement<double, 2> at_rest(const Arm& arm, double q1, double q2) {
  JointMeasurement<double, 2> y;
  y.ql_rad << q1, q2;
  y.qm_rad = y.ql_rad + arm.gravity(y.ql_rad).cwiseQuotient(arm.stiffness_Nm_per_rad);
  return y;
}

TEST(MomentumObserverOptions, RefusesNonPositiveGainsThresholdsOutOfOrderAndTooLargeAGainForThePeriod) {
  MomentumObserverOptions<double, 2> o;
  EXPECT_TRUE(o.valid());
  auto bad = [&](auto change) {
    MomentumObserverOptions<double, 2> b = o;
    change(b);
    return !b.valid();
  };
  EXPECT_TRUE(bad([](auto& b) { b.gain_per_s(1) = 0; }));
  EXPECT_TRUE(bad([](auto& b) { b.gain_per_s(0) = 1001; }));  // K_O T > 1 at 1 ms
  EXPECT_TRUE(bad([](auto& b) { b.contact_threshold_Nm(0) = 5; }));  // above collision (4)
  EXPECT_TRUE(bad([](auto& b) { b.contact_threshold_Nm(1) = 0; }));
  EXPECT_TRUE(bad([](auto& b) { b.collision_threshold_Nm(0) = std::numeric_limits<double>::quiet_NaN(); }));
  EXPECT_TRUE(bad([](auto& b) { b.period_s = 0; }));
}

TEST(MomentumObserver, AnInvalidObserverNeverUpdatesNorFlags) {
  const Arm arm = Arm::from_physical({});
  MomentumObserverOptions<double, 2> o;
  o.gain_per_s(0) = -1;
  MomentumObserver<Arm> obs(arm, o);
  EXPECT_FALSE(obs.valid());
  JointMeasurement<double, 2> y = at_rest(arm, 0.3, 0.2);
  y.qm_rad(0) += 1.0;  // 100 N m of spring torque the model does not expect
  EXPECT_FALSE(obs.update(y));
  EXPECT_FALSE(obs.detected());
  EXPECT_EQ(obs.joint(), -1);
}

TEST(MomentumObserver, IsZeroAtRestInStaticEquilibriumAndRefusesANonFiniteSample) {
  const Arm arm = Arm::from_physical({});
  MomentumObserver<Arm> obs(arm, {});
  const auto y = at_rest(arm, 0.3, -0.4);
  obs.reset(y);
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(obs.update(y));
  EXPECT_LT(obs.residual().cwiseAbs().maxCoeff(), 1e-12);
  auto nan = y;
  nan.dql_rad_s(1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(obs.update(nan));
  EXPECT_TRUE(obs.residual().allFinite());
  EXPECT_FALSE(obs.contact());
}

TEST(MomentumObserver, AHeldSpringTorqueWithTheLinksAtRestIsAnExternalTorqueOfTheOppositeSign) {
  // Links held still while the spring of joint 2 pushes 3 N m more than gravity needs: something
  // outside holds -3 N m on joint 2. With a = K_O T = 0.05 the first update integrates half the
  // step (trapezoid from the rest sample), so r_k = -3 (1 - (1 - a / 2) (1 - a)^(k - 1)).
  const Arm arm = Arm::from_physical({});
  MomentumObserverOptions<double, 2> o;  // K_O 50 1/s, contact 2, collision 4 N m
  MomentumObserver<Arm> obs(arm, o);
  auto y = at_rest(arm, 0.3, -0.4);
  obs.reset(y);
  y.qm_rad(1) += 3.0 / arm.stiffness_Nm_per_rad(1);
  int first_contact = -1;
  for (int k = 1; k <= 200; ++k) {
    obs.update(y);
    if (first_contact < 0 && obs.contact()) first_contact = k;
    if (k == 20) {
      EXPECT_NEAR(obs.residual()(1), -3.0 * (1 - 0.975 * std::pow(0.95, 19)), 1e-9);
    }
  }
  EXPECT_NEAR(obs.residual()(1), -3.0, 1e-3);
  EXPECT_LT(std::fabs(obs.residual()(0)), 1e-9);
  EXPECT_EQ(obs.level(1), ContactLevel::kContact);
  EXPECT_EQ(obs.level(0), ContactLevel::kNone);
  EXPECT_EQ(obs.joint(), 1);
  EXPECT_FALSE(obs.detected());  // 3 N m < the 4 N m collision level
  EXPECT_EQ(obs.latched_joint(), -1);
  // 3 (1 - 0.975 0.95^(k - 1)) > 2 first at k = 22.
  EXPECT_EQ(first_contact, 22);
}

template <class Model>
std::size_t allocations_in_updates(const Model& model) {
  using T = typename Model::Scalar;
  constexpr int N = Model::kDof;
  MomentumObserver<Model> obs(model, {});
  JointMeasurement<T, N> y;
  y.ql_rad.setConstant(T(0.3));
  y.qm_rad.setConstant(T(0.31));
  y.dql_rad_s.setConstant(T(0.2));
  fj::test::NoHeapScope scope;
  obs.reset(y);
  for (int k = 0; k < 200; ++k) {
    y.ql_rad += T(1e-3) * y.dql_rad_s;
    obs.update(y);
  }
  return scope.allocations();
}

TEST(MomentumObserverNoHeap, UpdatesInDoubleAndFloatOnTheTwoLinkArmAndTheIiwa) {
  EXPECT_EQ(allocations_in_updates(TwoLinkPlanarArm<double>::from_physical({})), 0u);
  EXPECT_EQ(allocations_in_updates(TwoLinkPlanarArm<float>::from_physical({})), 0u);
  auto iiwa_d = robots::lbr_iiwa14<double>();
  iiwa_d.stiffness_Nm_per_rad.setConstant(3000);
  iiwa_d.motor_inertia_kgm2.setConstant(0.3);
  auto iiwa_f = robots::lbr_iiwa14<float>();
  iiwa_f.stiffness_Nm_per_rad.setConstant(3000.0f);
  iiwa_f.motor_inertia_kgm2.setConstant(0.3f);
  EXPECT_EQ(allocations_in_updates(iiwa_d), 0u);
  EXPECT_EQ(allocations_in_updates(iiwa_f), 0u);
}

std::string paper_case1_with(const std::string& extra) {
  std::ifstream in(std::string(FJ_SCENARIO_DIR) + "/paper-case1.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str() + extra;
}

std::string scenario_error(const std::string& text) {
  try {
    (void)sim::parse_scenario(text, "test.yaml");
  } catch (const sim::ScenarioError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ExternalTorquesKey, ParsesEventsSumsOverlapsAndRoundTripsThroughJson) {
  const sim::Scenario s = sim::parse_scenario(
      paper_case1_with("external_torques:\n  - {joint: 1, torque_Nm: 5, start_s: 2.0, duration_s: 0.5}\n"
                       "  - {joint: 1, torque_Nm: -1, start_s: 2.4, duration_s: 1}\n"),
      "test.yaml");
  ASSERT_EQ(s.external_torques.size(), 2u);
  EXPECT_EQ(s.external_torques[0].joint, 1);
  EXPECT_EQ(sim::external_torque_at<2>(s.external_torques, 1.999)(1), 0.0);
  EXPECT_EQ(sim::external_torque_at<2>(s.external_torques, 2.0)(1), 5.0);
  EXPECT_EQ(sim::external_torque_at<2>(s.external_torques, 2.45)(1), 4.0);
  EXPECT_EQ(sim::external_torque_at<2>(s.external_torques, 2.5)(1), -1.0);
  EXPECT_EQ(sim::external_torque_at<2>(s.external_torques, 2.45)(0), 0.0);
  const sim::Scenario back = sim::parse_scenario(sim::to_json(s).dump(), "summary.json");
  ASSERT_EQ(back.external_torques.size(), 2u);
  EXPECT_EQ(back.external_torques[1].torque_Nm, -1.0);
  EXPECT_EQ(back.external_torques[1].start_s, 2.4);
  EXPECT_TRUE(sim::parse_scenario(paper_case1_with(""), "t.yaml").external_torques.empty());
}

TEST(ExternalTorquesKey, RefusesBadValuesNamingTheKey) {
  auto err = [](const std::string& event) {
    return scenario_error(paper_case1_with("external_torques:\n  - " + event + "\n"));
  };
  EXPECT_NE(err("{joint: 2, torque_Nm: 5, start_s: 0, duration_s: 1}").find("external_torques[0].joint"), std::string::npos);
  EXPECT_NE(err("{joint: 0.5, torque_Nm: 5, start_s: 0, duration_s: 1}").find("external_torques[0].joint"), std::string::npos);
  EXPECT_NE(err("{joint: 0, torque_Nm: .nan, start_s: 0, duration_s: 1}").find("external_torques[0].torque_Nm"), std::string::npos);
  EXPECT_NE(err("{joint: 0, torque_Nm: 5, start_s: -1, duration_s: 1}").find("external_torques[0].start_s"), std::string::npos);
  EXPECT_NE(err("{joint: 0, torque_Nm: 5, start_s: 0, duration_s: 0}").find("external_torques[0].duration_s"), std::string::npos);
  EXPECT_NE(err("{joint: 0, torque_Nm: 5, start_s: 0}").find("external_torques[0].duration_s"), std::string::npos);
  EXPECT_NE(err("{joint: 0, torque_Nm: 5, start_s: 0, duration_s: 1, force_N: 3}").find("external_torques[0]"), std::string::npos);
  EXPECT_NE(scenario_error(paper_case1_with("external_torques: 5\n")).find("external_torques"), std::string::npos);
}

}  // namespace momentum_observer_unit_test
}  // namespace fj
