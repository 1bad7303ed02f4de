#pragma once
// The serial arms of the tick-cost images and benchmarks, on any scalar, core headers only (the
// target images include this too):
//   N = 2: the paper's two-link arm built as a chain (equal to TwoLinkPlanarArm to 1e-12,
//          tests/unit/serial_chain_test.cpp), on the paper's sinusoid;
//   N = 3: three_joint_arm, N = 7: lbr_iiwa14 (the generated headers of fj/robots/), with the
//          elastic part and the C4 move of the host scenarios three_joint-move / iiwa14-move.
// The laws: the paper's adaptive law started from the true parameters, passivity_based with
// docs/robots.md's gain rule (all three rates 20 rad/s), and adaptive_passivity started from the
// true parameters with the chain default adaptation gain.
#include "fj/control/adaptive_controller.hpp"
#include "fj/control/adaptive_passivity_controller.hpp"
#include "fj/control/nonadaptive_controller.hpp"
#include "fj/control/passivity_based_controller.hpp"
#include "fj/model/serial_chain.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/robots/lbr_iiwa14.hpp"
#include "fj/robots/three_joint_arm.hpp"
#include "fj/trajectory/desired_trajectory.hpp"

namespace fj::test {

// Joints about z, link i along its x axis, gravity along -y: TwoLinkPlanarArm's convention.
template <class T>
SerialChain<T, 2> paper_arm_as_chain(const TwoLinkPhysicalParams<T>& p = {}) {
  SerialChain<T, 2> c;
  c.gravity_m_s2 = spatial::Vec3<T>(T(0), -p.gravity_m_s2, T(0));
  c.joints[1].origin_p_m = spatial::Vec3<T>(p.link1_length_m, T(0), T(0));
  const auto beam = [](T m, T l) {  // a uniform thin beam along x: m l^2 / 12 about y and z
    spatial::Mat3<T> I = spatial::Mat3<T>::Zero();
    I(1, 1) = I(2, 2) = m * l * l / T(12);
    return I;
  };
  c.set_link_inertial(0, p.link1_mass_kg, spatial::Vec3<T>(p.link1_length_m / T(2), T(0), T(0)),
                      beam(p.link1_mass_kg, p.link1_length_m));
  c.set_link_inertial(1, p.link2_mass_kg, spatial::Vec3<T>(p.link2_length_m / T(2), T(0), T(0)),
                      beam(p.link2_mass_kg, p.link2_length_m));
  c.motor_inertia_kgm2 = p.motor_inertia_kgm2;
  c.stiffness_Nm_per_rad = p.stiffness_Nm_per_rad;
  return c;
}

template <class T, int N>
SerialChain<T, N> elastic_arm() {
  static_assert(N == 2 || N == 3 || N == 7, "the arms are 2, 3 and 7 joints");
  if constexpr (N == 2) {
    return paper_arm_as_chain<T>();
  } else if constexpr (N == 3) {
    SerialChain<T, 3> a = robots::three_joint_arm<T>();
    a.motor_inertia_kgm2 << T(1.14), T(4.75), T(0.862);
    a.stiffness_Nm_per_rad << T(3000), T(5000), T(2000);
    return a;
  } else {
    SerialChain<T, 7> a = robots::lbr_iiwa14<T>();
    a.motor_inertia_kgm2 << T(0.6), T(0.6), T(0.3), T(0.3), T(0.1), T(0.05), T(0.05);
    a.stiffness_Nm_per_rad << T(5000), T(5000), T(3000), T(3000), T(1500), T(1000), T(1000);
    return a;
  }
}

template <class T, int N>
DesiredTrajectory<T, N> arm_move() {
  if constexpr (N == 2) {
    return paper_trajectory<T>();
  } else {
    DesiredTrajectory<T, N> d;
    d.kind = TrajectoryKind::kRestToRest;
    if constexpr (N == 7) {
      d.rest_to_rest.start_rad << T(0), T(0.3), T(0), T(-1.2), T(0), T(0.6), T(0);
      d.rest_to_rest.goal_rad << T(0.8), T(-0.2), T(0.5), T(-0.6), T(0.7), T(-0.3), T(0.9);
    } else {
      d.rest_to_rest.start_rad << T(0), T(-0.5), T(1.0);
      d.rest_to_rest.goal_rad << T(1.0), T(-1.2), T(1.8);
    }
    d.rest_to_rest.start_s = T(0);
    d.rest_to_rest.duration_s = T(3);
    return d;
  }
}

template <class T, int N>
AdaptiveController<SerialChain<T, N>> make_chain_adaptive(T period_s) {
  using Arm = SerialChain<T, N>;
  const Arm a = elastic_arm<T, N>();
  InitialEstimates<T, N, Arm::kParams> est;
  est.theta_hat = a.theta;
  est.J_hat = a.motor_inertia_kgm2;
  est.K_hat = a.stiffness_Nm_per_rad;
  AdaptationGains<T, N, Arm::kParams> g;
  if constexpr (N != 2) g.r = T(3000);  // about the arms' stiffness (the paper's 150 is its arm's)
  return AdaptiveController<Arm>(a, arm_move<T, N>(), TrackingGains<T, N>{}, g, est, period_s);
}

template <class T, int N>
PassivityBasedController<SerialChain<T, N>> make_chain_passivity(T period_s) {
  using Arm = SerialChain<T, N>;
  const Arm a = elastic_arm<T, N>();
  PassivityBasedGains<T, N> g;
  if constexpr (N != 2) {
    const Vec<T, N> q0 = arm_move<T, N>().sample(T(0)).q_rad;
    g.Kv_link_Nms_per_rad = T(20) * a.inertia(q0).diagonal();
    g.Kv_motor_Nms_per_rad = T(20) * a.motor_inertia_kgm2;
  }
  return PassivityBasedController<Arm>(a, arm_move<T, N>(), g, period_s);
}

template <class T, int N>
AdaptivePassivityController<SerialChain<T, N>> make_chain_adaptive_passivity(T period_s) {
  using Arm = SerialChain<T, N>;
  const Arm a = elastic_arm<T, N>();
  AdaptivePassivityGains<T, N, Arm::kParams> g;
  g.adaptation_gain = adaptive_passivity_default_gamma<Arm>();
  g.theta_hat0 = a.theta;
  return AdaptivePassivityController<Arm>(a, arm_move<T, N>(), g, period_s);
}

}  // namespace fj::test
