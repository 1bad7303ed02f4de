// The joint impedance law's static stiffness on the iiwa (fj/robots/lbr_iiwa14.hpp with
// iiwa14-move's elastic parameters), at iiwa14-move's start pose, with Franka's joint impedance
// example K_q = 600/600/600/600/250/150/50 N m/rad: a steady 5 N m push on one joint at a time,
// 2 s each. Prints commanded and measured stiffness per joint; exit 1 if one is off by more than
// 5 %. Not in make test (a 7-joint chain): build and run it by name, fj_impedance_iiwa.
#include <cstdio>

#include "fj/robots/lbr_iiwa14.hpp"
#include "joint_impedance_harness.hpp"

int main() {
  using namespace fj;
  using namespace fj::sim::impedance;
  auto arm = robots::lbr_iiwa14<double>();
  arm.motor_inertia_kgm2 << 0.6, 0.6, 0.3, 0.3, 0.1, 0.05, 0.05;
  arm.stiffness_Nm_per_rad << 5000, 5000, 3000, 3000, 1500, 1000, 1000;
  using Arm = decltype(arm);
  JointImpedanceGains<double, 7> g;
  g.stiffness_Nm_per_rad << 600, 600, 600, 600, 250, 150, 50;
  g.damping_Nms_per_rad << 50, 50, 50, 50, 30, 25, 15;
  g.inertia_ratio.setConstant(2);
  Vec<double, 7> q0;
  q0 << 0, 0.3, 0, -1.2, 0, 0.6, 0;
  double v_end = 0;
  const Vec<double, 7> k = static_stiffness<Arm>(arm, g, q0, 5.0, 2.0, &v_end);
  int bad = 0;
  for (int j = 0; j < 7; ++j) {
    const double e = 100 * (k(j) / g.stiffness_Nm_per_rad(j) - 1);
    std::printf("joint %d: commanded %.0f N m/rad, measured %.1f (%+.2f %%)\n", j + 1, g.stiffness_Nm_per_rad(j), k(j), e);
    if (!(e < 5 && e > -5)) ++bad;
  }
  std::printf("largest |q_l'| at the end %.2g rad/s\n", v_end);
  return bad ? 1 : 0;
}
