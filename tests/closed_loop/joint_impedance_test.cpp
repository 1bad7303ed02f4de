// The joint impedance law (fj/control/joint_impedance_controller.hpp) on the 3-joint arm
// (host_sim/robots/three_joint_arm.urdf, exact model, 1 kHz, torque held): its gains refused
// where they leave (0, K); at rest on its set point it holds; the storage function S never
// increases with no external torque, from a 0.1 rad offset, with and without torque feedback;
// under a steady push on one joint the link's static stiffness is the commanded K_q within 5 %.
// Measured numbers are printed (docs/interaction.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "fj/sim/builders.hpp"
#include "joint_impedance_harness.hpp"

#ifndef FJ_ROBOT_DIR
#define FJ_ROBOT_DIR "host_sim/robots"
#endif

namespace fj::sim::impedance {
namespace {

using Arm = SerialChain<double, 3>;

Arm three_joint_arm() {
  ModelSpec m;
  m.urdf = std::string(FJ_ROBOT_DIR) + "/three_joint_arm.urdf";
  m.gravity_m_s2 = 9.81;
  m.motor_inertia_kgm2 = {1.14, 4.75, 0.862};
  m.stiffness_Nm_per_rad = {3000, 5000, 2000};
  return build_chain_model<3>(m);
}

JointImpedanceGains<double, 3> gains(double rho) {
  JointImpedanceGains<double, 3> g;
  g.stiffness_Nm_per_rad << 600, 1000, 400;
  g.damping_Nms_per_rad << 60, 150, 30;
  g.inertia_ratio.setConstant(rho);
  return g;
}

const Vec<double, 3> kQ0(0.0, -0.5, 1.0);

TEST(JointImpedance, RefusesAStiffnessOutsideZeroToTheSpringsAndAnInertiaRatioBelowOne) {
  const Arm arm = three_joint_arm();
  EXPECT_TRUE(JointImpedanceController<Arm>(arm, hold<Arm>(kQ0), gains(2), kPeriod_s).config_status().ok());
  auto refused = [&](auto change) {
    JointImpedanceGains<double, 3> g = gains(2);
    change(g);
    return !JointImpedanceController<Arm>(arm, hold<Arm>(kQ0), g, kPeriod_s).config_status().ok();
  };
  EXPECT_TRUE(refused([](auto& g) { g.stiffness_Nm_per_rad(1) = 5000; }));  // = K
  EXPECT_TRUE(refused([](auto& g) { g.stiffness_Nm_per_rad(0) = -1; }));
  EXPECT_FALSE(refused([](auto& g) { g.stiffness_Nm_per_rad.setZero(); }));  // hand-guiding: 0 is allowed
  EXPECT_TRUE(refused([](auto& g) { g.guard.wall_stiffness_Nm_per_rad(1) = -1; }));
  EXPECT_TRUE(refused([](auto& g) { g.guard.velocity_limit_rad_s(2) = 0; }));
  EXPECT_TRUE(refused([](auto& g) { g.guard.lower_limit_rad(0) = 0.5, g.guard.upper_limit_rad(0) = 0.6; }));
  EXPECT_TRUE(refused([](auto& g) { g.damping_Nms_per_rad(2) = -1; }));
  EXPECT_TRUE(refused([](auto& g) { g.inertia_ratio(0) = 0.5; }));
}

// From rest at a 0.1 rad offset. The first tick's S may rise: the torque is held over the
// period from a state at rest (zero-order hold), a sampling effect that vanishes with T (measured
// 7.3e-7 J of 12.5 J at 1 ms, 2.8e-9 J at 0.25 ms, rho = 1: fourth order in T). Later rises
// are below 1e-10 of S(0) (measured 9.8e-10 J at 1 ms, rho = 1, the hold's tail; none at all in
// the other three runs).
TEST(JointImpedance, TheStorageFunctionNeverIncreasesWithoutExternalTorque) {
  const Arm arm = three_joint_arm();
  for (double rho : {1.0, 2.0}) {
    double first_rise[2] = {0, 0};
    int i = 0;
    for (double T : {1e-3, 2.5e-4}) {
      JointImpedanceController<Arm> law(arm, hold<Arm>(kQ0), gains(rho), T);
      PlantState<double, 3> x = static_state(arm, Vec<double, 3>(kQ0 + Vec<double, 3>(0.1, -0.1, 0.1)));
      const ImpedanceRun r = simulate(arm, law, x, Vec<double, 3>::Zero(), 1.5, kQ0, T);
      double later_rise = -1e300;
      for (std::size_t k = 2; k < r.storage_J.size(); ++k)
        later_rise = std::max(later_rise, r.storage_J[k] - r.storage_J[k - 1]);
      first_rise[i++] = r.storage_J[1] - r.storage_J[0];
      std::printf("rho %.0f, T %g s: S from %.4g J to %.3g J in 1.5 s; rise in the first tick %.3g J, largest later %.3g J\n",
                  rho, T, r.storage_J.front(), r.storage_J.back(), first_rise[i - 1], later_rise);
      EXPECT_LE(later_rise, 1e-10 * r.storage_J.front()) << rho << " " << T;
      EXPECT_LT(first_rise[i - 1], 1e-5 * r.storage_J.front()) << rho << " " << T;
      EXPECT_LT(r.storage_J.back(), 1e-4 * r.storage_J.front()) << rho << " " << T;
      EXPECT_LT((x.ql_rad - kQ0).cwiseAbs().maxCoeff(), 1e-3) << rho << " " << T;  // back on its set point
    }
    EXPECT_LT(first_rise[1], first_rise[0] / 16) << rho;  // at least second order in T
  }
}

TEST(JointImpedance, TheStaticStiffnessUnderASteadyPushIsTheCommandedOneWithinFivePercent) {
  const Arm arm = three_joint_arm();
  double v_end = 0;
  const Vec<double, 3> k = static_stiffness(arm, gains(2), kQ0, 10.0, 1.5, &v_end);
  const Vec<double, 3> commanded = gains(2).stiffness_Nm_per_rad;
  for (int j = 0; j < 3; ++j) {
    std::printf("joint %d: commanded %.0f N m/rad, measured %.1f (%+.2f %%)\n", j + 1, commanded(j), k(j),
                100 * (k(j) / commanded(j) - 1));
    EXPECT_NEAR(k(j) / commanded(j), 1.0, 0.05) << j;
  }
  std::printf("largest |q_l'| at the end %.2g rad/s\n", v_end);
  EXPECT_LT(v_end, 2e-3);  // settled: ringing below 0.1 mrad at the modes' 20+ rad/s
}

}  // namespace
}  // namespace fj::sim::impedance
