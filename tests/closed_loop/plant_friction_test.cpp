// Friction in the plant (fj/model/joint_friction.hpp): stick below the breakaway torque with the
// creep its tanh regularisation allows, slip above it, and dissipation only: the energy the arm
// loses equals the integral of the friction power, which is never negative.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "fj/model/one_link_arm.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/sim/plant.hpp"

namespace fj::sim {
namespace {

// A single link without gravity behind a motor with Coulomb + Stribeck friction: breakaway
// F_c + F_s = 1.5 N m, v_e = 1 mrad/s.
struct StickRig {
  OneLinkArm<double> arm = OneLinkArm<double>::from_physical(
      {.link_mass_kg = 1.0, .link_length_m = 0.5, .gravity_m_s2 = 0.0});
  PlantOptions<double, 1> options() const {
    PlantOptions<double, 1> o;
    o.motor_friction.coulomb_Nm << 1.0;
    o.motor_friction.stribeck_Nm << 0.5;
    o.motor_friction.stribeck_velocity_rad_s << 0.05;
    o.motor_friction.smoothing_velocity_rad_s = 1e-3;
    return o;
  }
  struct Run {
    double max_motor_speed_rad_s = 0;
    double max_net_torque_Nm = 0;  // |tau - K (q_m - q_l)|: what the friction holds
    double final_motor_speed_rad_s = 0;
    double motor_travel_rad = 0;
  };
  // tau held on the motor for `duration_s` from rest at the spring's (zero) equilibrium.
  Run run(double tau_Nm, double duration_s) const {
    const Plant<OneLinkArm<double>> p(arm, options());
    PlantState<double, 1> x;
    Run r;
    const double h = 1e-4;
    for (long i = 0; i < static_cast<long>(duration_s / h); ++i) {
      x = p.step(x, Vec<double, 1>::Constant(tau_Nm), h);
      r.max_motor_speed_rad_s = std::max(r.max_motor_speed_rad_s, std::abs(x.dqm_rad_s(0)));
      r.max_net_torque_Nm = std::max(
          r.max_net_torque_Nm, std::abs(tau_Nm - arm.stiffness_Nm_per_rad(0) * (x.qm_rad(0) - x.ql_rad(0))));
    }
    r.final_motor_speed_rad_s = x.dqm_rad_s(0);
    r.motor_travel_rad = x.qm_rad(0);
    return r;
  }
};

TEST(PlantFriction, StickHoldsAMotorAtRestBelowBreakawayWithinTheStatedCreep) {
  const StickRig rig;
  const double breakaway_Nm = 1.5, v_e = 1e-3;
  for (const double fraction : {0.25, 0.5, 0.9}) {
    const double tau = fraction * breakaway_Nm;
    const StickRig::Run r = rig.run(tau, 2.0);
    // The stated creep bound, v_e atanh(tau / (F_c + F_s)) (|v| << v_s). Measured excess over
    // it: 0.2 % at a quarter of the breakaway torque, 1.1 % at 0.9 of it, from the link swinging
    // on its spring (the net torque on the rotor reaches 1.003 tau) and the Stribeck level's
    // decay; so 2 %.
    const double creep_bound_rad_s = 1.02 * v_e * std::atanh(fraction);
    std::printf("tau = %.2f breakaway (net up to %.4f): max creep %.4e rad/s (stated %.4e), travel in 2 s "
                "%.3e rad\n",
                fraction, r.max_net_torque_Nm / breakaway_Nm, r.max_motor_speed_rad_s,
                v_e * std::atanh(fraction), r.motor_travel_rad);
    ASSERT_LT(r.max_net_torque_Nm, breakaway_Nm);
    EXPECT_LE(r.max_motor_speed_rad_s, creep_bound_rad_s);
    EXPECT_LE(std::abs(r.motor_travel_rad), creep_bound_rad_s * 2.0);
  }
}

TEST(PlantFriction, AboveBreakawayTheMotorSlides) {
  const StickRig rig;
  // Half the breakaway torque sticks; 1.1 times it breaks away and slides.
  const StickRig::Run below = rig.run(0.5 * 1.5, 1.0);
  const StickRig::Run above = rig.run(1.1 * 1.5, 1.0);
  EXPECT_LT(below.max_motor_speed_rad_s, 1e-3);
  EXPECT_GT(above.max_motor_speed_rad_s, 0.1) << "no slip above breakaway";
}

TEST(PlantFriction, SlidingFrictionIsCoulombPlusStribeckPlusViscous) {
  JointFriction<double, 1> f;
  f.coulomb_Nm << 0.3;
  f.stribeck_Nm << 0.2;
  f.stribeck_velocity_rad_s << 0.1;
  f.viscous_Nms_per_rad << 0.05;
  for (const double v : {-2.0, -0.1, 0.05, 0.5, 3.0}) {
    const double expected = (0.3 + 0.2 * std::exp(-(v / 0.1) * (v / 0.1))) * (v > 0 ? 1 : -1) + 0.05 * v;
    // |v| >= 50 v_e: tanh is 1 to 1e-43.
    EXPECT_NEAR(f.torque_Nm(Vec<double, 1>::Constant(v))(0), expected, 1e-15) << v;
  }
  EXPECT_EQ(f.torque_Nm(Vec<double, 1>::Zero())(0), 0.0);
  EXPECT_TRUE(f.validate().ok());
  f.stribeck_velocity_rad_s << 0;
  EXPECT_FALSE(f.validate().ok()) << "a Stribeck level needs its velocity";
}

// Released from a moving, deflected state with tau = 0, gravity on, friction on both sides:
// energy never rises, and E(0) - E(t) equals the integral of friction_power_W (trapezoid over
// the RK4 steps) to within the integrators' errors.
TEST(PlantFriction, FrictionOnlyDissipatesAndAccountsForTheEnergyLost) {
  const auto m = TwoLinkPlanarArm<double>::from_physical({});
  PlantOptions<double, 2> o;
  o.motor_friction.coulomb_Nm << 0.4, 0.2;
  o.motor_friction.stribeck_Nm << 0.2, 0.1;
  o.motor_friction.stribeck_velocity_rad_s << 0.05, 0.05;
  o.link_friction.coulomb_Nm << 0.1, 0.05;
  o.link_friction.stribeck_Nm << 0.05, 0.05;
  o.link_friction.stribeck_velocity_rad_s << 0.02, 0.02;
  o.motor_viscous_Nms_per_rad << 0.02, 0.01;
  o.link_viscous_Nms_per_rad << 0.01, 0.01;
  const Plant<TwoLinkPlanarArm<double>> p(m, o);
  PlantState<double, 2> x;
  x.ql_rad << 0.3, 1.0;
  x.dql_rad_s << 1.5, -2.0;
  x.qm_rad << 0.5, 0.8;
  x.dqm_rad_s << -1.0, 3.0;
  const double e0 = p.energy_J(x);
  double e = e0, dissipated = 0, min_power = 0;
  const double h = 1e-4;
  for (int i = 0; i < 50000; ++i) {
    const double p0 = p.friction_power_W(x);
    x = p.step(x, Vec<double, 2>::Zero(), h);
    const double p1 = p.friction_power_W(x);
    min_power = std::min({min_power, p0, p1});
    dissipated += 0.5 * h * (p0 + p1);
    const double e2 = p.energy_J(x);
    ASSERT_LE(e2, e + 1e-9) << "energy rose at step " << i;
    e = e2;
  }
  const double lost = e0 - e;
  std::printf("5 s: energy lost %.6f J, friction work %.6f J, mismatch %.2e J\n", lost, dissipated,
              std::abs(lost - dissipated));
  EXPECT_GE(min_power, 0.0);
  EXPECT_GT(lost, 0.1) << "friction removed nothing";
  EXPECT_NEAR(lost, dissipated, 1e-3 * lost);
}

}  // namespace
}  // namespace fj::sim
