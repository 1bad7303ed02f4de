// The plant's joint friction (fj/model/joint_friction.hpp) against MuJoCo's joint `damping` and
// `frictionloss`, where the two models coincide. The arm: one link (inertia a, no gravity) and
// one rotor (inertia J), a fixed tendon q_m - q_l of stiffness K as the spring (the MJCF of
// mujoco_elastic_plant_test.cpp, one joint); both RK4 at 1 ms, MuJoCo's torque through
// qfrc_applied on the rotor.
//   - viscous: MuJoCo's `damping` is the same term D q' (RK4 integrates it explicitly): agree to
//     rounding;
//   - Coulomb in sliding: `frictionloss` F is a dry-friction constraint whose force is clamped to
//     +-F; while the joint slides its force is exactly F, and ours is F tanh(v / v_e) = F to 1e-40
//     at |v| > 50 v_e: they agree to the integrators' difference (MuJoCo at 1 ms, ours at 0.1 ms,
//     the step its tanh needs near rest), measured 5.6e-8 rad, bound 1e-6;
//   - stuck below the breakaway torque: neither holds exactly (MuJoCo's constraint is soft, ours
//     is a steep tanh): ours creeps within its stated bound, v_e atanh(tau / F), MuJoCo at its
//     soft constraint's rate (below), both a thousandth of the sliding motion.
// Printed: each measured difference.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fj/model/one_link_arm.hpp"
#include "fj/sim/plant.hpp"

namespace fj::sim {
// Named: the test files of a target build as one translation unit (CMake unity build).
namespace mujoco_friction_test {

constexpr double kLinkInertia = 0.08, kJ = 0.1, kK = 100, kH = 1e-3;

struct Friction {
  double motor_viscous = 0, link_viscous = 0, motor_coulomb = 0, link_coulomb = 0;
};

std::string mjcf(const Friction& f) {
  std::ostringstream x;
  x.precision(17);
  x << "<mujoco model=\"friction\">\n<option timestep=\"" << kH << "\" integrator=\"RK4\" gravity=\"0 0 0\"/>\n"
    << "<worldbody>\n"
    << "<body name=\"link\"><joint name=\"q\" type=\"hinge\" axis=\"0 0 1\" damping=\"" << f.link_viscous
    << "\" frictionloss=\"" << f.link_coulomb << "\"/><inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\""
    << kLinkInertia << ' ' << kLinkInertia << ' ' << kLinkInertia << "\"/></body>\n"
    << "<body name=\"rotor\" pos=\"5 0 0\"><joint name=\"m\" type=\"hinge\" axis=\"0 0 1\" damping=\""
    << f.motor_viscous << "\" frictionloss=\"" << f.motor_coulomb << "\"/><inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\""
    << kJ << ' ' << kJ << ' ' << kJ << "\"/></body>\n"
    << "</worldbody>\n<tendon><fixed name=\"spring\" stiffness=\"" << kK
    << "\" springlength=\"0\"><joint joint=\"m\" coef=\"1\"/><joint joint=\"q\" coef=\"-1\"/></fixed></tendon>\n"
    << "</mujoco>\n";
  return x.str();
}

struct Comparison {
  double max_position_difference_rad = 0;
  double ours_motor_travel_rad = 0, mujoco_motor_travel_rad = 0;
  double min_abs_motor_speed_rad_s = 1e300;
};

// Both from the same state, tau held on the rotor, `steps` MuJoCo RK4 steps of 1 ms; ours in
// `substeps` RK4 steps each (the tanh at v_e = 1 mrad/s on J = 0.1 kg m^2 with F = 0.5 N m needs
// h < 2.78 v_e J / F = 0.56 ms, joint_friction.hpp).
Comparison compare(const Friction& f, PlantState<double, 1> x, double tau_Nm, int steps, int substeps = 1) {
  Comparison c;
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "fj_friction_crosscheck.xml";
  std::ofstream(path) << mjcf(f);
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  EXPECT_NE(m, nullptr) << err;
  if (m == nullptr) return c;
  mjData* d = mj_makeData(m);
  const int jq = mj_name2id(m, mjOBJ_JOINT, "q"), jm = mj_name2id(m, mjOBJ_JOINT, "m");
  const int pq = m->jnt_qposadr[jq], pm = m->jnt_qposadr[jm], vq = m->jnt_dofadr[jq], vm = m->jnt_dofadr[jm];
  d->qpos[pq] = x.ql_rad(0);
  d->qpos[pm] = x.qm_rad(0);
  d->qvel[vq] = x.dql_rad_s(0);
  d->qvel[vm] = x.dqm_rad_s(0);
  d->qfrc_applied[vm] = tau_Nm;

  OneLinkArm<double> arm;
  arm.theta << kLinkInertia, 0.0;
  arm.motor_inertia_kgm2 << kJ;
  arm.stiffness_Nm_per_rad << kK;
  PlantOptions<double, 1> o;
  o.motor_viscous_Nms_per_rad << f.motor_viscous;
  o.link_viscous_Nms_per_rad << f.link_viscous;
  o.motor_friction.coulomb_Nm << f.motor_coulomb;
  o.link_friction.coulomb_Nm << f.link_coulomb;
  const Plant<OneLinkArm<double>> plant(arm, o);
  const double qm0 = x.qm_rad(0);
  for (int k = 0; k < steps; ++k) {
    for (int i = 0; i < substeps; ++i) x = plant.step(x, Vec<double, 1>::Constant(tau_Nm), kH / substeps);
    mj_step(m, d);
    c.max_position_difference_rad = std::max({c.max_position_difference_rad, std::abs(d->qpos[pm] - x.qm_rad(0)),
                                              std::abs(d->qpos[pq] - x.ql_rad(0))});
    c.min_abs_motor_speed_rad_s = std::min({c.min_abs_motor_speed_rad_s, std::abs(x.dqm_rad_s(0)), std::abs(d->qvel[vm])});
  }
  c.ours_motor_travel_rad = x.qm_rad(0) - qm0;
  c.mujoco_motor_travel_rad = d->qpos[pm] - qm0;
  mj_deleteData(d);
  mj_deleteModel(m);
  return c;
}

PlantState<double, 1> deflected(double dqm_rad_s) {
  PlantState<double, 1> x;
  x.ql_rad << 0.1;
  x.qm_rad << 0.15;
  x.dqm_rad_s << dqm_rad_s;
  return x;
}

TEST(MujocoFriction, ViscousDampingMatchesMujocoJointDamping) {
  const Comparison c = compare({.motor_viscous = 0.3, .link_viscous = 0.1}, deflected(2.0), 0.5, 1000);
  std::printf("viscous: 1 s, max |q - q_MuJoCo| = %.2e rad\n", c.max_position_difference_rad);
  EXPECT_LT(c.max_position_difference_rad, 1e-9);
}

TEST(MujocoFriction, SlidingCoulombFrictionMatchesMujocoFrictionloss) {
  // Link and rotor spinning at 20 rad/s, no torque: they decelerate at about 3 rad/s^2 and the
  // rotor stays far above 50 v_e for the whole second (checked); ours in 0.1 ms steps.
  PlantState<double, 1> x = deflected(20.0);
  x.dql_rad_s << 20.0;
  const Comparison c = compare({.motor_coulomb = 0.5, .link_coulomb = 0.05}, x, 0.0, 1000, 10);
  std::printf("sliding Coulomb: 1 s, slowest |q_m'| %.2f rad/s, max |q - q_MuJoCo| = %.2e rad\n",
              c.min_abs_motor_speed_rad_s, c.max_position_difference_rad);
  ASSERT_GT(c.min_abs_motor_speed_rad_s, 50 * 1e-3);
  EXPECT_LT(c.max_position_difference_rad, 1e-6);
}

TEST(MujocoFriction, BothHoldTheRotorBelowBreakaway) {
  // From rest at the spring's equilibrium, half the breakaway torque on the rotor for 1 s.
  PlantState<double, 1> x;
  const double F = 0.5, tau = 0.25;
  const Comparison c = compare({.motor_coulomb = F}, x, tau, 1000, 10);
  // Ours: 1 s at the stated creep bound (plant_friction_test.cpp: within 2 % of it).
  const double ours_bound_rad = 1.02 * 1e-3 * std::atanh(tau / F);
  // MuJoCo's frictionloss is a soft constraint: at rest its force f satisfies a_ref = R f with
  // a_ref = -b v, b = 2 / (d_max timeconst), R = (1 - d0) / d0 / J (default solref 0.02 s,
  // solimp d0 = 0.9, d_max = 0.95), so it creeps at v = R tau / b = 2.6 mrad/s here.
  const double b = 2 / (0.95 * 0.02), R = (1 - 0.9) / 0.9 / kJ;
  const double mujoco_creep_rad = R * tau / b;
  std::printf("stuck at tau = F / 2: travel in 1 s: ours %.3e rad (bound %.3e), MuJoCo %.3e rad (soft constraint "
              "%.3e)\n",
              c.ours_motor_travel_rad, ours_bound_rad, c.mujoco_motor_travel_rad, mujoco_creep_rad);
  EXPECT_GT(c.ours_motor_travel_rad, 0.0);
  EXPECT_LE(c.ours_motor_travel_rad, ours_bound_rad);
  // Within 10 %: the spring's share of the rotor's inverse inertia, and the start, are left out.
  EXPECT_NEAR(c.mujoco_motor_travel_rad, mujoco_creep_rad, 0.1 * mujoco_creep_rad);
  // Above the breakaway both slide, a thousand times further.
  const Comparison slide = compare({.motor_coulomb = F}, x, 2 * F, 1000, 10);
  EXPECT_GT(slide.ours_motor_travel_rad, 1.0);
  EXPECT_GT(slide.mujoco_motor_travel_rad, 1.0);
  std::printf("sliding from rest at tau = 2 F: 1 s, max |q - q_MuJoCo| = %.2e rad\n", slide.max_position_difference_rad);
}

}  // namespace mujoco_friction_test
}  // namespace fj::sim
