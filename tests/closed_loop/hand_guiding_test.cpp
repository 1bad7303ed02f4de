// Hand-guiding (joint_impedance with zero stiffness and the guards of
// fj/interaction/joint_guard.hpp) and joint_impedance as a scenario law (docs/interaction.md):
// - the guards' torque is its formula, it never adds energy beyond its wall potential, and the
//   law with guards makes no heap allocation, in double and float;
// - on the 3-joint arm the law's storage function (with the walls' potential) never increases
//   from a start inside a wall with the velocity damping engaged;
// - scenario iiwa14-handguide (2 s): the pushed arm yields, the base joint stops in its wall
//   short of the joint limit, its speed stays at the velocity limit within the margin the
//   damping gives; without the push the arm stays at rest;
// - the scenario law on the 3-joint arm is the law stepped on the plant directly; on the paper's
//   two-link arm it yields to a push; the paths it does not run on refuse it by name.
// Measured numbers are printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "alloc_trap.hpp"
#include "fj/interaction/joint_guard.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/sim/serial_chains.hpp"
#include "joint_impedance_harness.hpp"

#ifndef FJ_ROBOT_DIR
#define FJ_ROBOT_DIR "host_sim/robots"
#endif

namespace fj::sim::impedance {
namespace {

using Arm3 = SerialChain<double, 3>;

Arm3 guided_arm() {
  ModelSpec m;
  m.urdf = std::string(FJ_ROBOT_DIR) + "/three_joint_arm.urdf";
  m.gravity_m_s2 = 9.81;
  m.motor_inertia_kgm2 = {1.14, 4.75, 0.862};
  m.stiffness_Nm_per_rad = {3000, 5000, 2000};
  return build_chain_model<3>(m);
}

template <class T>
JointGuardOptions<T, 3> guard3() {
  JointGuardOptions<T, 3> o;
  o.lower_limit_rad << T(-2), T(-1.5), T(-1);
  o.upper_limit_rad << T(2), T(0.5), T(2.5);
  o.wall_width_rad << T(0.1), T(0.2), T(0.1);
  o.wall_stiffness_Nm_per_rad << T(800), T(1200), T(500);
  o.wall_damping_Nms_per_rad << T(60), T(90), T(30);
  o.velocity_limit_rad_s << T(0.3), T(0.2), T(0.4);
  o.velocity_damping_Nms_per_rad << T(100), T(300), T(50);
  return o;
}

TEST(HandGuiding, TheGuardsTorqueIsItsFormulaAndNeverAddsEnergyBeyondTheWallPotential) {
  const JointGuardOptions<double, 3> o = guard3<double>();
  ASSERT_TRUE(o.validate().ok());
  // Joint 0 0.03 rad into its upper wall moving out at 0.1 rad/s; joint 1 free at 0.5 rad/s
  // (0.3 above its limit); joint 2 0.02 rad into its lower wall at -0.6 rad/s.
  const Vec<double, 3> th(2.0 - 0.1 + 0.03, 0.0, -1.0 + 0.1 - 0.02), dth(-0.1, 0.5, -0.6);
  const Vec<double, 3> tau = joint_guard_torque_Nm(o, th, dth);
  EXPECT_NEAR(tau(0), -800 * 0.03 - 60 * -0.1, 1e-12);
  EXPECT_NEAR(tau(1), -300 * (0.5 - 0.2), 1e-12);
  EXPECT_NEAR(tau(2), -500 * -0.02 - 30 * -0.6 + 50 * (0.6 - 0.4), 1e-12);
  EXPECT_NEAR(joint_guard_potential_J(o, th), 0.5 * 800 * 0.03 * 0.03 + 0.5 * 500 * 0.02 * 0.02, 1e-12);
  // Power theta'^T (w + v) <= -dW/dt over a grid of states, in double and float.
  double worst = -1e9;
  float worst_f = -1e9f;
  const JointGuardOptions<float, 3> of = guard3<float>();
  for (double a = -2.2; a <= 2.7; a += 0.05)
    for (double v = -1.0; v <= 1.0; v += 0.05) {
      const Vec<double, 3> x = Vec<double, 3>::Constant(a), dx(v, -v, 0.5 * v);
      const double h = 1e-7;
      const double dW = (joint_guard_potential_J(o, Vec<double, 3>(x + h * dx)) -
                         joint_guard_potential_J(o, Vec<double, 3>(x - h * dx))) / (2 * h);
      worst = std::max(worst, dx.dot(joint_guard_torque_Nm(o, x, dx)) + dW);
      const Vec<float, 3> xf = x.cast<float>(), dxf = dx.cast<float>();
      Vec<float, 3> grad;
      for (int j = 0; j < 3; ++j) grad(j) = of.wall_stiffness_Nm_per_rad(j) * joint_guard_penetration_rad(of, j, xf(j));
      worst_f = std::max(worst_f, dxf.dot(joint_guard_torque_Nm(of, xf, dxf)) + dxf.dot(grad));
    }
  std::printf("guards: max of theta'^T (w + v) + dW/dt over the grid: %.2e W (double), %.2e W (float)\n", worst,
              static_cast<double>(worst_f));
  EXPECT_LE(worst, 1e-6);
  EXPECT_LE(worst_f, 1e-4f);
  // Refused: walls that cross, a negative gain, a velocity limit that is not positive.
  JointGuardOptions<double, 3> bad = o;
  bad.upper_limit_rad(1) = -1.2;
  EXPECT_FALSE(bad.validate().ok());
  bad = o;
  bad.wall_damping_Nms_per_rad(2) = -1;
  EXPECT_FALSE(bad.validate().ok());
  bad = o;
  bad.velocity_limit_rad_s(0) = 0;
  EXPECT_FALSE(bad.validate().ok());
}

// Ten steps of the law with every guard engaged (a wall on joint 1, the velocity limit on 0 and 1).
template <class Model>
std::size_t allocations_in_guided_steps(const Model& arm) {
  using T = typename Model::Scalar;
  constexpr int N = Model::kDof;
  JointImpedanceGains<T, N> g;
  g.stiffness_Nm_per_rad.setZero();
  const JointGuardOptions<T, 3> o = guard3<T>();
  g.guard.lower_limit_rad = o.lower_limit_rad.template head<N>();
  g.guard.upper_limit_rad = o.upper_limit_rad.template head<N>();
  g.guard.wall_width_rad = o.wall_width_rad.template head<N>();
  g.guard.wall_stiffness_Nm_per_rad = o.wall_stiffness_Nm_per_rad.template head<N>();
  g.guard.wall_damping_Nms_per_rad = o.wall_damping_Nms_per_rad.template head<N>();
  g.guard.velocity_limit_rad_s = o.velocity_limit_rad_s.template head<N>();
  g.guard.velocity_damping_Nms_per_rad = o.velocity_damping_Nms_per_rad.template head<N>();
  const Vec<T, N> q = Vec<T, 3>(T(0), T(0.4), T(1)).template head<N>();
  const Vec<T, N> dq = Vec<T, 3>(T(0.4), T(0.5), T(0)).template head<N>();
  DesiredTrajectory<T, N> d;
  d.kind = TrajectoryKind::kRestToRest;
  d.rest_to_rest.start_rad = q;
  d.rest_to_rest.goal_rad = q;
  JointImpedanceController<Model> law(arm, d, g, T(1e-3));
  EXPECT_TRUE(law.config_status().ok());
  const JointMeasurement<T, N> y{q, dq, q, dq};
  EXPECT_NE(joint_guard_torque_Nm(g.guard, q, dq)(1), T(0));
  fj::test::NoHeapScope scope;
  for (std::uint64_t k = 0; k < 10; ++k) (void)law.step(y, RunTime<T>::of_ticks(k, 1000000));
  return scope.allocations();
}

TEST(HandGuiding, TheLawWithGuardsMakesNoHeapAllocationInDoubleAndFloat) {
  EXPECT_EQ(allocations_in_guided_steps(guided_arm()), 0u);
  EXPECT_EQ(allocations_in_guided_steps(TwoLinkPlanarArm<float>::from_physical({})), 0u);
}

// Zero stiffness, the 3-joint arm released at rest 0.15 rad inside joint 1's upper wall: the
// wall pushes it out, the velocity damping engages (joint 1's limit is 0.2 rad/s), and S (with
// W) never increases after the first tick (the zero-order hold's rise, as in joint_impedance_test).
TEST(HandGuiding, TheStorageFunctionWithTheWallsNeverIncreasesFromAStartInsideAWall) {
  const Arm3 arm = guided_arm();
  JointImpedanceGains<double, 3> g;
  g.stiffness_Nm_per_rad.setZero();
  g.damping_Nms_per_rad << 30, 40, 15;
  g.inertia_ratio.setConstant(2);
  g.guard = guard3<double>();
  const Vec<double, 3> q0(0.0, 0.45, 1.0);  // joint 1's wall begins at 0.3 rad
  JointImpedanceController<Arm3> law(arm, hold<Arm3>(q0), g, kPeriod_s);
  ASSERT_TRUE(law.config_status().ok());
  PlantState<double, 3> x = static_state(arm, q0);
  const ImpedanceRun r = simulate(arm, law, x, Vec<double, 3>::Zero(), 1.5, q0);
  double largest_rise = 0;
  for (std::size_t k = 2; k < r.storage_J.size(); ++k)
    largest_rise = std::max(largest_rise, r.storage_J[k] - r.storage_J[k - 1]);
  std::printf("3-joint arm from 0.15 rad inside a wall: S %.4f J -> %.3e J in 1.5 s, first tick %+.2e J, "
              "largest rise after it %.2e J, joint 1 at %.4f rad\n",
              r.storage_J.front(), r.storage_J.back(), r.storage_J[1] - r.storage_J[0], largest_rise, x.ql_rad(1));
  EXPECT_LT(r.storage_J.back(), 0.05 * r.storage_J.front());
  EXPECT_LE(largest_rise, 1e-10 * r.storage_J.front());
  EXPECT_LT(x.ql_rad(1), 0.5 - 0.2 + 0.01);  // out of the wall (its start 0.3 rad; the spring's deflection)
}

double column_max(const TraceTable& tr, const std::string& c, bool absolute) {
  double m = -1e300;
  for (std::size_t k = 0; k < tr.rows(); ++k) m = std::max(m, absolute ? std::abs(tr.at(k, tr.column(c))) : tr.at(k, tr.column(c)));
  return m;
}

double value_at(const TraceTable& tr, const std::string& c, double t_s) {
  const std::size_t t = tr.column("t");
  for (std::size_t k = 0; k < tr.rows(); ++k)
    if (tr.at(k, t) >= t_s - 1e-9) return tr.at(k, tr.column(c));
  return tr.at(tr.rows() - 1, tr.column(c));
}

// iiwa14-handguide: a 15 N m push on the base joint (ramped over 80 ms) from 0.1 s to the end and
// an 8 N m push on the elbow from 0.2 s to 0.6 s. Predictions from the scenario's numbers:
// - the base joint's motor speed settles at v_max + dv, dv = (tau - D v_max) / (D + d_v);
// - it comes to rest in its upper wall, past the wall's start by tau / k_w (the wall holds the
//   push) plus the spring's deflection tau / K (the link leads the motor by it);
// the margins on top of these are the measured transients (printed).
TEST(HandGuiding, OnTheIiwaThePushedArmYieldsStopsInItsWallAndKeepsToItsVelocityLimit) {
  enable_serial_chains();
  const Scenario sc = load_scenario(resolve_scenario_path("iiwa14-handguide"));
  const RunResult run = simulate(sc);
  ASSERT_FALSE(run.summary.at("diverged").get<bool>()) << run.summary.at("diverged_reason");
  const TraceTable& tr = run.trace;
  const ControllerSpec& c = sc.controller;
  double push_Nm = 0;
  for (const auto& e : sc.external_torques)
    if (e.joint == 0) push_Nm += e.torque_Nm;
  ASSERT_EQ(push_Nm, 15.0);
  const double v_max = c.velocity_limit_rad_s[0], D = c.damping_Nms_per_rad[0], d_v = c.velocity_damping_Nms_per_rad[0];
  const double dv = (push_Nm - D * v_max) / (D + d_v);
  const double wall_start = c.upper_limit_rad[0] - c.wall_width_rad[0];
  const double rest = wall_start + push_Nm / c.wall_stiffness_Nm_per_rad[0] + push_Nm / sc.model.stiffness_Nm_per_rad[0];
  const double q0 = sc.initial.ql_rad[0], q3 = sc.initial.ql_rad[3];
  // Yields: the base joint moves along its push, the elbow along its push.
  const double moved_base = value_at(tr, "ql_1", 1.0) - q0, moved_elbow = value_at(tr, "ql_4", 1.0) - q3;
  EXPECT_GT(moved_base, 0.4);
  EXPECT_LT(moved_elbow, -0.2);
  // Stops in its wall.
  const double q_max = column_max(tr, "ql_1", false), q_end = tr.at(tr.rows() - 1, tr.column("ql_1"));
  const double dq_end = std::abs(tr.at(tr.rows() - 1, tr.column("dql_1")));
  EXPECT_LE(q_max, rest + 2e-3);
  EXPECT_NEAR(q_end, rest, 1e-3);
  EXPECT_LT(q_max, c.upper_limit_rad[0] - 0.05);  // the joint limit is never reached
  EXPECT_LT(dq_end, 0.01);
  // Speed: the motor's (where the guard acts) and the link's 50 ms means.
  const double motor_peak = column_max(tr, "dqm_1", true);
  double link_mean_peak = 0;
  const std::size_t dql = tr.column("dql_1");
  for (std::size_t k = 0; k + 50 <= tr.rows(); k += 50) {
    double sum = 0;
    for (std::size_t i = k; i < k + 50; ++i) sum += tr.at(i, dql);
    link_mean_peak = std::max(link_mean_peak, std::abs(sum / 50));
  }
  const double link_peak = column_max(tr, "dql_1", true);
  std::printf("iiwa14-handguide: base moved %+.3f rad by 1 s, elbow %+.3f rad; base at rest at %.4f rad (max %.4f), "
              "predicted %.4f, limit %.4f; speed limit %.3f + dv %.4f = %.4f rad/s: motor peak %.4f, link 50 ms mean "
              "peak %.4f, link peak %.4f rad/s\n",
              moved_base, moved_elbow, q_end, q_max, rest, c.upper_limit_rad[0], v_max, dv, v_max + dv, motor_peak,
              link_mean_peak, link_peak);
  EXPECT_LE(motor_peak, v_max + dv + 3e-3);
  EXPECT_GE(motor_peak, v_max);  // the limit was reached (the push alone would drive 15 / D = 0.75 rad/s)
  EXPECT_LE(link_mean_peak, v_max + dv + 3e-3);
}

// The same arm without the push: it stays at rest (the gravity compensation's error from the
// static iteration is all that could move it).
TEST(HandGuiding, OnTheIiwaWithoutAPushTheArmStaysAtRest) {
  enable_serial_chains();
  Scenario sc = load_scenario(resolve_scenario_path("iiwa14-handguide"));
  sc.external_torques.clear();
  const RunResult run = simulate(sc);
  ASSERT_FALSE(run.summary.at("diverged").get<bool>());
  const TraceTable& tr = run.trace;
  double drift = 0, speed = 0;
  for (int j = 0; j < 7; ++j) {
    const std::string n = std::to_string(j + 1);
    for (std::size_t k = 0; k < tr.rows(); ++k) {
      drift = std::max(drift, std::abs(tr.at(k, tr.column("ql_" + n)) - sc.initial.ql_rad[static_cast<std::size_t>(j)]));
      speed = std::max(speed, std::abs(tr.at(k, tr.column("dql_" + n))));
    }
  }
  std::printf("iiwa14-handguide without the push, 2 s: max |q - q0| %.1e rad, max |q'| %.1e rad/s\n", drift, speed);
  EXPECT_LT(drift, 1e-8);
  EXPECT_LT(speed, 1e-8);
}

// paper-case1's arm with the scenario law: K_q 40/30 N m/rad against K 100/80, a 2 N m push on
// joint 1 for the whole second.
std::string paper_impedance_yaml(const std::string& extra) {
  return R"(name: paper-impedance
duration_s: 1
control: {period_s: 0.001, plant_substeps: 10}
model:
  type: two_link_planar_arm
  links: [{mass_kg: 1.0, length_m: 0.5}, {mass_kg: 0.8, length_m: 0.4}]
  gravity_m_s2: 9.81
  motor_inertia_kgm2: [0.1, 0.05]
  stiffness_Nm_per_rad: [100, 80]
plant: {torque_limit_Nm: null}
trajectory: {type: rest_to_rest, start_rad: [1.1, 1.1], goal_rad: [1.1, 1.1], start_s: 0, move_duration_s: 1}
initial_state: {ql_rad: [1.1, 1.1], dql_rad_s: [0, 0], qm_rad: static, dqm_rad_s: [0, 0]}
controller:
  type: joint_impedance
  stiffness_Nm_per_rad: [40, 30]
  damping_Nms_per_rad: [4, 2]
  inertia_ratio: [2, 2]
external_torques:
  - {joint: 1, torque_Nm: 2, start_s: 0, duration_s: 1}
)" + extra;
}

std::string run_error(const Scenario& sc) {
  try {
    (void)simulate(sc);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

// three_joint-impedance held at its start (K_q 600/1000/400, D 60/150/30, rho 2: the gains of
// joint_impedance_test.cpp) with a 10 N m push on joint 1 for the whole second: fj-sim's run is
// the law stepped on the plant directly (the harness), number for number.
TEST(JointImpedanceScenario, OnTheThreeJointArmItIsTheLawSteppedOnThePlant) {
  enable_serial_chains();
  Scenario sc = load_scenario(resolve_scenario_path("three_joint-impedance"));
  sc.duration_s = 1;
  sc.trajectory.goal_rad = sc.trajectory.start_rad;
  sc.external_torques.push_back({1, 10.0, 0.0, 1.0});
  const RunResult run = simulate(sc);
  ASSERT_FALSE(run.summary.at("diverged").get<bool>()) << run.summary.at("diverged_reason");
  EXPECT_EQ(run.summary.at("controller"), "joint_impedance");
  const Arm3 arm = guided_arm();
  JointImpedanceGains<double, 3> g;
  g.stiffness_Nm_per_rad << 600, 1000, 400;
  g.damping_Nms_per_rad << 60, 150, 30;
  g.inertia_ratio.setConstant(2);
  const Vec<double, 3> q0(0, -0.5, 1);
  JointImpedanceController<Arm3> law(arm, hold<Arm3>(q0), g, kPeriod_s);
  PlantState<double, 3> x = static_state(arm, q0);
  (void)simulate(arm, law, x, Vec<double, 3>(0, 10, 0), 0.999, q0);  // the trace's last row is t = 0.999 s
  const TraceTable& tr = run.trace;
  const std::size_t last = tr.rows() - 1;
  double diff = 0;
  for (int j = 0; j < 3; ++j) {
    diff = std::max(diff, std::abs(tr.at(last, tr.column("ql_" + std::to_string(j + 1))) - x.ql_rad(j)));
    diff = std::max(diff, std::abs(tr.at(last, tr.column("qm_" + std::to_string(j + 1))) - x.qm_rad(j)));
  }
  std::printf("3-joint arm, joint_impedance from the scenario vs the law on the plant: max |diff| %.1e rad; "
              "joint 1 moved %.5f rad under 10 N m (10 / K_q = %.5f)\n", diff, x.ql_rad(1) - q0(1), 10.0 / 1000);
  EXPECT_LT(diff, 1e-9);
  EXPECT_GT(x.ql_rad(1) - q0(1), 0.005);  // it yields to the push
}

// The paper's arm runs it (1 s, a 2 N m push on joint 1); the paths it does not run on refuse it
// by name, and bad keys are named.
TEST(JointImpedanceScenario, OnThePapersArmItYieldsAndOtherPathsRefuseIt) {
  const Scenario sc = parse_scenario(paper_impedance_yaml("path: direct\n"), "paper-impedance.yaml");
  const RunResult run = simulate(sc);
  ASSERT_FALSE(run.summary.at("diverged").get<bool>()) << run.summary.at("diverged_reason");
  const TraceTable& tr = run.trace;
  const double moved = tr.at(tr.rows() - 1, tr.column("ql_2")) - 1.1;
  std::printf("paper arm, joint_impedance: joint 2 moved %.4f rad under 2 N m by 1 s\n", moved);
  EXPECT_GT(moved, 0.02);
  // The firmware path, float and the HIL tools' with_law refuse it by name.
  const std::string firmware = run_error(parse_scenario(paper_impedance_yaml("path: firmware\n"), "f.yaml"));
  EXPECT_NE(firmware.find("joint_impedance runs in fj-sim only, on the direct path"), std::string::npos) << firmware;
  Scenario fl = sc;
  fl.scalar = "float";
  EXPECT_NE(run_error(fl).find("joint_impedance runs in fj-sim only"), std::string::npos);
  // Bad keys name the key.
  const auto parse_error = [](const std::string& text) {
    try {
      (void)parse_scenario(text, "bad.yaml");
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const auto edited = [](const std::string& from, const std::string& to) {
    std::string t = paper_impedance_yaml("");
    return t.replace(t.find(from), from.size(), to);
  };
  std::string e = parse_error(edited("damping_Nms_per_rad: [4, 2]", "damping_Nms_per_rad: [4, -2]"));
  EXPECT_NE(e.find("controller.damping_Nms_per_rad: must be >= 0"), std::string::npos) << e;
  e = parse_error(edited("  inertia_ratio: [2, 2]", "  inertia_ratio: [2, 2]\n  lower_limit_rad: [0, 0]"));
  EXPECT_NE(e.find("controller.lower_limit_rad: lower_limit_rad and upper_limit_rad go together"), std::string::npos)
      << e;
  e = parse_error(edited("  inertia_ratio: [2, 2]", "  inertia_ratio: [2, 2]\n  lower_limit_rad: [0, 0]\n"
                                                    "  upper_limit_rad: [0.1, 1]"));
  EXPECT_NE(e.find("controller.upper_limit_rad[0]: must exceed lower_limit_rad by more than 2 wall_width_rad"),
            std::string::npos)
      << e;
  e = parse_error(edited("  inertia_ratio: [2, 2]", "  inertia_ratio: [2, 2]\n  velocity_limit_rad_s: [1, 0]"));
  EXPECT_NE(e.find("controller.velocity_limit_rad_s: must be > 0"), std::string::npos) << e;
  // The keys round-trip through the resolved scenario (summary.json params).
  const auto js = to_json(load_scenario(resolve_scenario_path("iiwa14-handguide")));
  EXPECT_EQ(to_json(parse_scenario(js.dump(), "rt.json")), js);
  EXPECT_EQ(js.at("controller").at("velocity_limit_rad_s").size(), 7u);
}

}  // namespace
}  // namespace fj::sim::impedance
