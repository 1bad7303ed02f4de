#pragma once
// controller.type joint_impedance: its gains from the scenario's `controller` section
// (ControllerSpec, parsed in scenario.cpp; keys in docs/interaction.md), in the scalar T.
#include <limits>

#include "fj/control/joint_impedance_controller.hpp"
#include "fj/sim/builders.hpp"
#include "fj/sim/scenario.hpp"

namespace fj::sim {

template <class T, int N>
JointImpedanceGains<T, N> build_joint_impedance_gains(const ControllerSpec& c) {
  JointImpedanceGains<T, N> g;
  g.stiffness_Nm_per_rad = to_vec<T, N>(c.stiffness_Nm_per_rad);
  g.damping_Nms_per_rad = to_vec<T, N>(c.damping_Nms_per_rad);
  g.inertia_ratio = to_vec<T, N>(c.inertia_ratio);
  JointGuardOptions<T, N>& o = g.guard;
  if (!c.lower_limit_rad.empty()) o.lower_limit_rad = to_vec<T, N>(c.lower_limit_rad);
  if (!c.upper_limit_rad.empty()) o.upper_limit_rad = to_vec<T, N>(c.upper_limit_rad);
  o.wall_width_rad = to_vec<T, N>(c.wall_width_rad);
  o.wall_stiffness_Nm_per_rad = to_vec<T, N>(c.wall_stiffness_Nm_per_rad);
  o.wall_damping_Nms_per_rad = to_vec<T, N>(c.wall_damping_Nms_per_rad);
  if (!c.velocity_limit_rad_s.empty()) o.velocity_limit_rad_s = to_vec<T, N>(c.velocity_limit_rad_s);
  o.velocity_damping_Nms_per_rad = to_vec<T, N>(c.velocity_damping_Nms_per_rad);
  return g;
}

}  // namespace fj::sim
