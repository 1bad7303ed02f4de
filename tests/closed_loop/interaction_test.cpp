// The collision monitor in the loop (scenario keys interaction and joint_walls,
// docs/interaction.md): on the firmware path (double and float) a 5 N m pulse is detected on the
// pulsed joint after the observer's lag and the reaction takes over from that tick on; on the
// direct path the 3-joint arm runs into a joint wall (three_joint-collision, 2 s) and each
// reaction is compared with none: detected within a few ticks of the contact, a lower peak
// contact torque, and for gravity and reflex the arm off the wall at the end. The reaction's
// torque is its formula on the exact states. Measured numbers are printed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "fj/interaction/static_link_position.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/sim/builders.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/sim/serial_chains.hpp"

namespace fj::sim {
namespace {

double first_collision_s(const RunResult& run, int* joint) {
  for (const auto& e : run.summary.at("interaction").at("events"))
    if (e.at("level") == "collision") {
      *joint = e.at("joint").get<int>();
      return e.at("t_s").get<double>();
    }
  return -1;
}

Scenario paper_pulse(const char* path, const char* scalar) {
  Scenario s = load_scenario(resolve_scenario_path("paper-case1"), "passivity_based");
  s.path = path;
  s.scalar = scalar;
  s.duration_s = 1.2;
  s.external_torques.push_back({1, 5.0, 0.5, 0.5});
  s.interaction.enabled = true;
  s.interaction.observer_gain_per_s = {50, 50};
  s.interaction.contact_threshold_Nm = {1, 1};
  s.interaction.collision_threshold_Nm = {2.5, 2.5};
  s.interaction.reaction = "gravity";
  return s;
}

TEST(InteractionInTheLoop, TheFirmwareLoopDetectsAPulseOnItsJointAfterTheLagAndReactsFromThatTick) {
  double detected[2] = {0, 0};
  int i = 0;
  for (const char* scalar : {"double", "float"}) {
    const RunResult run = simulate(paper_pulse("firmware", scalar));
    ASSERT_FALSE(run.summary.at("diverged").get<bool>()) << run.summary.at("diverged_reason");
    int joint = -1;
    const double t_s = first_collision_s(run, &joint);
    EXPECT_EQ(joint, 1) << scalar;
    // The ideal lag reaches 2.5 of 5 N m after ln 2 / K_O = 13.9 ms; the bus adds its latency.
    EXPECT_GT(t_s - 0.5, 0.0135) << scalar;
    EXPECT_LT(t_s - 0.5, 0.0175) << scalar;
    const auto& in = run.summary.at("interaction");
    EXPECT_EQ(in.at("reactions").get<int>(), 1);
    EXPECT_EQ(in.at("reaction_t_s").get<double>(), t_s);
    const TraceTable& tr = run.trace;
    const std::size_t reacting = tr.column("reacting"), t = tr.column("t");
    for (std::size_t k = 0; k < tr.rows(); ++k)
      ASSERT_EQ(tr.at(k, reacting), tr.at(k, t) >= t_s - 1e-9 ? 1.0 : 0.0) << scalar << " t " << tr.at(k, t);
    std::printf("paper-case1 firmware path (%s): detected on joint %d %.1f ms after the onset\n", scalar, joint,
                1e3 * (t_s - 0.5));
    detected[i++] = t_s;
  }
  EXPECT_NEAR(detected[1], detected[0], 1.5e-3);  // float within a tick of double
}

struct WallRun {
  double delay_s = -1;
  int joint = -1;
  double peak_Nm = 0;
  double final_Nm = 0;
  double formula_error_Nm = 0;  // max |tau - reaction formula| over the reacting rows
};

WallRun wall_run(const std::string& reaction) {
  enable_serial_chains();
  Scenario s = load_scenario(resolve_scenario_path("three_joint-collision"));
  s.interaction.reaction = reaction;
  const RunResult run = simulate(s);
  EXPECT_FALSE(run.summary.at("diverged").get<bool>()) << run.summary.at("diverged_reason");
  const TraceTable& tr = run.trace;
  WallRun w;
  double onset = -1;
  const std::size_t ext = tr.column("tau_ext_2");
  for (std::size_t k = 0; k < tr.rows() && onset < 0; ++k)
    if (tr.at(k, ext) != 0) onset = tr.at(k, 0);
  w.delay_s = first_collision_s(run, &w.joint) - onset;
  w.peak_Nm = run.summary.at("peak_wall_torque_Nm").at(1).get<double>();
  w.final_Nm = std::fabs(tr.at(tr.rows() - 1, ext));
  if (reaction == "gravity") {
    // tau = g(q_bar(theta)) - D theta' on the controller's (exact) model, D = sqrt(K J).
    const auto model = build_chain_model<3>(s.model);
    const Vec<double, 3> D = model.stiffness_Nm_per_rad.cwiseProduct(model.motor_inertia_kgm2).cwiseSqrt();
    for (std::size_t k = 0; k < tr.rows(); ++k) {
      if (tr.at(k, tr.column("reacting")) == 0) continue;
      Vec<double, 3> qm, dqm, tau;
      for (int j = 0; j < 3; ++j) {
        const std::string i = std::to_string(j + 1);
        qm(j) = tr.at(k, tr.column("qm_" + i));
        dqm(j) = tr.at(k, tr.column("dqm_" + i));
        tau(j) = tr.at(k, tr.column("tau_" + i));
      }
      const Vec<double, 3> expect = motor_side_gravity_Nm(model, qm) - D.cwiseProduct(dqm);
      w.formula_error_Nm = std::max(w.formula_error_Nm, (tau - expect).cwiseAbs().maxCoeff());
    }
  }
  std::printf("three_joint-collision %-7s: detected on joint %d %.0f ms after the onset, peak %.1f N m, at the end %.1f N m\n",
              reaction.c_str(), w.joint, 1e3 * w.delay_s, w.peak_Nm, w.final_Nm);
  return w;
}

TEST(InteractionInTheLoop, EveryReactionCutsThePeakWallTorqueAndGravityAndReflexLeaveTheWall) {
  const WallRun none = wall_run("none");
  EXPECT_GT(none.final_Nm, 100.0);  // the law presses on into the wall
  for (const char* r : {"none", "stop", "gravity", "reflex"}) {
    const WallRun w = r == std::string("none") ? none : wall_run(r);
    EXPECT_EQ(w.joint, 1) << r;
    EXPECT_GT(w.delay_s, 0.0) << r;
    EXPECT_LT(w.delay_s, 0.005) << r;
    if (r == std::string("none")) continue;
    EXPECT_LT(w.peak_Nm, 0.4 * none.peak_Nm) << r;
    if (r != std::string("stop")) {
      EXPECT_EQ(w.final_Nm, 0.0) << r;
    }
    if (r == std::string("gravity")) {
      EXPECT_LT(w.formula_error_Nm, 1e-9);
    }
  }
}

}  // namespace
}  // namespace fj::sim
