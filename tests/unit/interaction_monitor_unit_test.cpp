// The collision monitor's contract without a closed loop (fj/interaction/interaction_monitor.hpp,
// static_link_position.hpp): q_bar(theta) solves K (theta - q_bar) = g(q_bar); the law's torque
// passes until a collision; each reaction's torque is its formula, latched until
// clear_reaction(); level changes are logged with their tick and joint; no heap in react() in
// float and double; and the scenario keys interaction and joint_walls: parsed, refused with the
// key named, round-tripped; the wall's torque is a one-sided spring-damper.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "alloc_trap.hpp"
#include "fj/interaction/interaction_monitor.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/sim/scenario.hpp"

namespace fj {
namespace interaction_monitor_unit_test {

using Arm = TwoLinkPlanarArm<double>;
using Monitor = InteractionMonitor<Arm>;

JointMeasurement<double, 2> at_rest(const Arm& arm, double q1, double q2) {
  JointMeasurement<double, 2> y;
  y.ql_rad << q1, q2;
  y.qm_rad = y.ql_rad + arm.gravity(y.ql_rad).cwiseQuotient(arm.stiffness_Nm_per_rad);
  return y;
}

InteractionOptions<double, 2> options(CollisionReaction r) {
  InteractionOptions<double, 2> o;  // K_O 50 1/s, contact 2, collision 4 N m
  o.reaction = r;
  o.damping_Nms_per_rad << 3, 2;
  o.stop_stiffness_Nm_per_rad << 500, 400;
  o.reflex_gain = 2;
  return o;
}

TEST(StaticLinkPosition, SolvesTheSpringGravityBalanceOnTheTwoLinkArm) {
  const Arm arm = Arm::from_physical({});
  for (double a : {-1.0, 0.2, 1.3}) {
    Vec<double, 2> theta;
    theta << a, 0.5 - a;
    const Vec<double, 2> q = static_link_position(arm, theta, 8);
    const Vec<double, 2> residual = arm.stiffness_Nm_per_rad.cwiseProduct(theta - q) - arm.gravity(q);
    EXPECT_LT(residual.cwiseAbs().maxCoeff(), 1e-6) << a;
    // The default iteration count against the converged one.
    EXPECT_LT((motor_side_gravity_Nm(arm, theta) - arm.gravity(q)).cwiseAbs().maxCoeff(), 1e-3) << a;
  }
}

TEST(InteractionOptions, RefusesNegativeDampingStiffnessOrReflexGainAndABadObserver) {
  EXPECT_TRUE(options(CollisionReaction::kStop).valid());
  auto bad = [](auto change) {
    InteractionOptions<double, 2> o = options(CollisionReaction::kStop);
    change(o);
    return !o.valid();
  };
  EXPECT_TRUE(bad([](auto& o) { o.damping_Nms_per_rad(1) = -1; }));
  EXPECT_TRUE(bad([](auto& o) { o.stop_stiffness_Nm_per_rad(0) = std::numeric_limits<double>::quiet_NaN(); }));
  EXPECT_TRUE(bad([](auto& o) { o.reflex_gain = -0.5; }));
  EXPECT_TRUE(bad([](auto& o) { o.observer.contact_threshold_Nm(0) = 10; }));
  const Arm arm = Arm::from_physical({});
  InteractionOptions<double, 2> o = options(CollisionReaction::kReflex);
  o.reflex_gain = -1;
  Monitor m(arm, o);
  EXPECT_FALSE(m.valid());
  Vec<double, 2> law;
  law << 1, 2;
  JointMeasurement<double, 2> y = at_rest(arm, 0.3, 0.2);
  EXPECT_EQ(m.react(y, law, 0), law);
  y.qm_rad(0) += 1;
  EXPECT_EQ(m.react(y, law, 1), law);
}

// The links held still while the spring of joint 2 pushes 6 N m more than gravity needs: r_2
// goes to -6 N m as the discrete lag r_k = -6 (1 - (1 - a/2)(1 - a)^(k-1)), a = K_O T = 0.05:
// contact (2 N m) first at k = 9, collision (4 N m) at k = 22.
struct Pushed {
  Arm arm = Arm::from_physical({});
  JointMeasurement<double, 2> rest = at_rest(arm, 0.3, -0.4);
  JointMeasurement<double, 2> pushed = [this] {
    JointMeasurement<double, 2> y = rest;
    y.qm_rad(1) += 6.0 / arm.stiffness_Nm_per_rad(1);
    y.dqm_rad_s << 0.1, -0.2;
    return y;
  }();
  Vec<double, 2> law = (Vec<double, 2>() << 7, -7).finished();
};

TEST(InteractionMonitor, PassesTheLawUntilTheCollisionThenLatchesTheStopHoldUntilCleared) {
  Pushed p;
  Monitor m(p.arm, options(CollisionReaction::kStop));
  ASSERT_TRUE(m.valid());
  EXPECT_EQ(m.react(p.rest, p.law, 100), p.law);
  int first_reaction = -1;
  for (int k = 1; k <= 40; ++k) {
    const Vec<double, 2> tau = m.react(p.pushed, p.law, static_cast<Tick>(100 + k));
    if (m.reacting() && first_reaction < 0) {
      first_reaction = k;
      // Held where the motors were at the detection: no stiffness term yet.
      const Vec<double, 2> expect = motor_side_gravity_Nm(p.arm, p.pushed.qm_rad) -
                                    options(CollisionReaction::kStop).damping_Nms_per_rad.cwiseProduct(p.pushed.dqm_rad_s);
      EXPECT_LT((tau - expect).cwiseAbs().maxCoeff(), 1e-12);
    }
    if (!m.reacting()) {
      EXPECT_EQ(tau, p.law) << k;
    }
  }
  EXPECT_EQ(first_reaction, 22);
  EXPECT_EQ(m.reaction_tick(), 122u);
  EXPECT_EQ(m.reactions(), 1u);
  // The motors moved 0.01 rad on joint 1 since: the hold pulls back with K_s.
  JointMeasurement<double, 2> moved = p.pushed;
  moved.qm_rad(0) += 0.01;
  const Vec<double, 2> tau = m.react(moved, p.law, 141);
  const Vec<double, 2> expect = motor_side_gravity_Nm(p.arm, p.pushed.qm_rad) +
                                Vec<double, 2>(-5.0, 0.0) - Vec<double, 2>(0.3, -0.4);
  EXPECT_LT((tau - expect).cwiseAbs().maxCoeff(), 1e-12);
  // Latched while the residual stays; cleared only explicitly, and the observer restarts.
  EXPECT_TRUE(m.reacting());
  m.clear_reaction();
  EXPECT_FALSE(m.reacting());
  EXPECT_EQ(m.react(p.pushed, p.law, 142), p.law);
  EXPECT_EQ(m.residual()(1), 0.0);
  // The log: contact at k = 9, collision at k = 22, on joint index 1.
  ASSERT_EQ(m.event_count(), 2);
  EXPECT_EQ(m.event(0).tick, 109u);
  EXPECT_EQ(m.event(0).joint, 1);
  EXPECT_EQ(m.event(0).level, ContactLevel::kContact);
  EXPECT_EQ(m.event(1).tick, 122u);
  EXPECT_EQ(m.event(1).level, ContactLevel::kCollision);
  EXPECT_EQ(m.contact_events(), 1u);
  EXPECT_EQ(m.collision_events(), 1u);
}

TEST(InteractionMonitor, GravityAndReflexTorquesFollowTheMotorAnglesAndTheResidual) {
  for (CollisionReaction r : {CollisionReaction::kGravity, CollisionReaction::kReflex, CollisionReaction::kNone}) {
    Pushed p;
    const InteractionOptions<double, 2> o = options(r);
    Monitor m(p.arm, o);
    m.react(p.rest, p.law, 0);
    Vec<double, 2> tau = p.law;
    for (int k = 1; k <= 30; ++k) tau = m.react(p.pushed, p.law, static_cast<Tick>(k));
    EXPECT_EQ(m.level(), ContactLevel::kCollision);
    if (r == CollisionReaction::kNone) {
      EXPECT_FALSE(m.reacting());
      EXPECT_EQ(tau, p.law);
      continue;
    }
    ASSERT_TRUE(m.reacting()) << describe(r);
    Vec<double, 2> expect = motor_side_gravity_Nm(p.arm, p.pushed.qm_rad) - o.damping_Nms_per_rad.cwiseProduct(p.pushed.dqm_rad_s);
    if (r == CollisionReaction::kReflex) {
      expect += 2.0 * m.residual();
      EXPECT_LT(m.residual()(1), -4.0);  // along the push: the arm yields
    }
    EXPECT_LT((tau - expect).cwiseAbs().maxCoeff(), 1e-12) << describe(r);
  }
}

template <class Model>
std::size_t allocations_in_react(const Model& model) {
  using T = typename Model::Scalar;
  InteractionOptions<T, 2> o;
  o.reaction = CollisionReaction::kReflex;
  InteractionMonitor<Model> m(model, o);
  JointMeasurement<T, 2> y;
  y.ql_rad.setConstant(T(0.3));
  y.qm_rad.setConstant(T(0.4));  // far from static: a collision within a few ticks
  const Vec<T, 2> law = Vec<T, 2>::Constant(T(1));
  fj::test::NoHeapScope scope;
  for (int k = 0; k < 200; ++k) (void)m.react(y, law, static_cast<Tick>(k));
  EXPECT_TRUE(m.reacting());
  return scope.allocations();
}

TEST(InteractionMonitorNoHeap, ReactsInDoubleAndFloat) {
  EXPECT_EQ(allocations_in_react(TwoLinkPlanarArm<double>::from_physical({})), 0u);
  EXPECT_EQ(allocations_in_react(TwoLinkPlanarArm<float>::from_physical({})), 0u);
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

TEST(InteractionKeys, ParseRoundTripAndBuildTheMonitorOptions) {
  const sim::Scenario s = sim::parse_scenario(
      paper_case1_with("interaction:\n  contact_threshold_Nm: [1, 2]\n  collision_threshold_Nm: [3, 4]\n"
                       "  reaction: reflex\n  reflex_gain: 0.5\n  observer_gain_per_s: [100, 200]\n"
                       "joint_walls:\n  - {joint: 1, position_rad: 0.2, side: lower, stiffness_Nm_per_rad: 1000}\n"),
      "test.yaml");
  ASSERT_TRUE(s.interaction.enabled);
  EXPECT_EQ(s.interaction.reaction, "reflex");
  ASSERT_EQ(s.joint_walls.size(), 1u);
  EXPECT_FALSE(s.joint_walls[0].upper);
  const sim::Scenario back = sim::parse_scenario(sim::to_json(s).dump(), "summary.json");
  EXPECT_EQ(back.interaction.collision_threshold_Nm, s.interaction.collision_threshold_Nm);
  EXPECT_EQ(back.interaction.observer_gain_per_s, s.interaction.observer_gain_per_s);
  EXPECT_EQ(back.interaction.reflex_gain, 0.5);
  ASSERT_EQ(back.joint_walls.size(), 1u);
  EXPECT_EQ(back.joint_walls[0].stiffness_Nm_per_rad, 1000.0);
  const Arm arm = Arm::from_physical({});
  const auto o = sim::build_interaction_options<float, 2>(s.interaction, s.period_s, arm);
  EXPECT_TRUE(o.valid());
  EXPECT_EQ(o.reaction, CollisionReaction::kReflex);
  EXPECT_EQ(o.observer.gain_per_s(1), 200.0f);
  // Defaults: D = sqrt(K J), K_s = K.
  EXPECT_FLOAT_EQ(o.damping_Nms_per_rad(0),
                  static_cast<float>(std::sqrt(arm.stiffness_Nm_per_rad(0) * arm.motor_inertia_kgm2(0))));
  EXPECT_FLOAT_EQ(o.stop_stiffness_Nm_per_rad(1), static_cast<float>(arm.stiffness_Nm_per_rad(1)));
  EXPECT_FALSE(sim::parse_scenario(paper_case1_with(""), "t.yaml").interaction.enabled);
}

TEST(InteractionKeys, RefuseBadValuesNamingTheKey) {
  auto err = [](const std::string& section) { return scenario_error(paper_case1_with(section)); };
  const std::string th = "interaction:\n  contact_threshold_Nm: [1, 2]\n  collision_threshold_Nm: [3, 4]\n";
  EXPECT_NE(err(th + "  reaction: brake\n").find("interaction.reaction"), std::string::npos);
  EXPECT_NE(err("interaction:\n  contact_threshold_Nm: [5, 2]\n  collision_threshold_Nm: [3, 4]\n")
                .find("interaction.contact_threshold_Nm"), std::string::npos);
  EXPECT_NE(err("interaction:\n  contact_threshold_Nm: [1, 2]\n").find("interaction.collision_threshold_Nm"),
            std::string::npos);
  EXPECT_NE(err(th + "  observer_gain_per_s: [50, 2000]\n").find("interaction.observer_gain_per_s"), std::string::npos);
  EXPECT_NE(err(th + "  reflex_gain: -1\n").find("interaction.reflex_gain"), std::string::npos);
  EXPECT_NE(err(th + "  gain: 1\n").find("interaction.gain"), std::string::npos);
  EXPECT_NE(err("joint_walls:\n  - {joint: 2, position_rad: 0, side: upper, stiffness_Nm_per_rad: 1}\n")
                .find("joint_walls[0].joint"), std::string::npos);
  EXPECT_NE(err("joint_walls:\n  - {joint: 0, position_rad: 0, side: up, stiffness_Nm_per_rad: 1}\n")
                .find("joint_walls[0].side"), std::string::npos);
  EXPECT_NE(err("joint_walls:\n  - {joint: 0, position_rad: 0, side: upper, stiffness_Nm_per_rad: 0}\n")
                .find("joint_walls[0].stiffness_Nm_per_rad"), std::string::npos);
}

TEST(JointWall, PushesBackOnlyWhilePenetratedAndNeverPulls) {
  const std::vector<sim::JointWallSpec> walls{{0, 0.5, true, 1000, 10}, {1, -0.2, false, 2000, 0}};
  auto tau = [&](double q0, double dq0, double q1) {
    return sim::wall_torque_Nm<2>(walls, Vec<double, 2>(q0, q1), Vec<double, 2>(dq0, 0));
  };
  EXPECT_EQ(tau(0.4, 1, 0)(0), 0.0);
  EXPECT_NEAR(tau(0.51, 1, 0)(0), -(10.0 + 10.0), 1e-9);
  EXPECT_EQ(tau(0.51, -5, 0)(0), 0.0);  // leaving faster than the spring pushes: no pull
  EXPECT_NEAR(tau(0, 0, -0.3)(1), 200.0, 1e-9);
  EXPECT_EQ(tau(0, 0, -0.1)(1), 0.0);
}

}  // namespace interaction_monitor_unit_test
}  // namespace fj
