#pragma once
// Scenario keys of physical interaction (docs/interaction.md has them with their units):
//   interaction: the momentum observer in the loop, its per-joint thresholds and the reaction;
//   joint_walls: unilateral penalty spring-dampers on joint angles in the plant (an obstacle a
//                moving joint runs into; direct path).
// Host-side only.
#include <cmath>
#include <string>
#include <vector>

#include "fj/interaction/interaction_monitor.hpp"
#include "fj/math/types.hpp"

namespace fj::sim {

struct InteractionSpec {
  bool enabled = false;
  std::vector<double> observer_gain_per_s;       // K_O per joint [1/s]; empty: 50
  std::vector<double> contact_threshold_Nm;      // per joint, required
  std::vector<double> collision_threshold_Nm;    // per joint, required, >= contact
  std::string reaction = "none";                 // none | stop | gravity | reflex
  std::vector<double> damping_Nms_per_rad;       // per joint; empty: sqrt(K_i J_i)
  std::vector<double> stop_stiffness_Nm_per_rad; // per joint; empty: K_i
  double reflex_gain = 1;                        // K_R [1]
};

// Joint `joint` (0-based) meets a wall at position_rad: side "upper" pushes back while
// q > position_rad, "lower" while q < position_rad, with
// tau = -stiffness (q - position) - damping q' (never pulling: clipped at zero).
struct JointWallSpec {
  int joint = 0;
  double position_rad = 0;
  bool upper = true;
  double stiffness_Nm_per_rad = 0;
  double damping_Nms_per_rad = 0;
};

template <int N>
Vec<double, N> wall_torque_Nm(const std::vector<JointWallSpec>& walls, const Vec<double, N>& q_rad,
                              const Vec<double, N>& dq_rad_s) {
  Vec<double, N> tau = Vec<double, N>::Zero();
  for (const JointWallSpec& w : walls) {
    if (w.joint < 0 || w.joint >= N) continue;
    const double pen = w.upper ? q_rad(w.joint) - w.position_rad : w.position_rad - q_rad(w.joint);
    if (!(pen > 0)) continue;
    const double push = w.stiffness_Nm_per_rad * pen + (w.upper ? 1 : -1) * w.damping_Nms_per_rad * dq_rad_s(w.joint);
    if (push > 0) tau(w.joint) += w.upper ? -push : push;
  }
  return tau;
}

inline CollisionReaction reaction_of(const std::string& name) {
  if (name == "stop") return CollisionReaction::kStop;
  if (name == "gravity") return CollisionReaction::kGravity;
  if (name == "reflex") return CollisionReaction::kReflex;
  return CollisionReaction::kNone;
}

// The monitor's options in S for a controller model with stiffness K and motor inertia J.
template <class S, int N, class Model>
InteractionOptions<S, N> build_interaction_options(const InteractionSpec& spec, double period_s,
                                                   const Model& model) {
  InteractionOptions<S, N> o;
  for (int i = 0; i < N; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const double k = static_cast<double>(model.stiffness_Nm_per_rad(i));
    const double j = static_cast<double>(model.motor_inertia_kgm2(i));
    o.observer.gain_per_s(i) = static_cast<S>(spec.observer_gain_per_s.empty() ? 50.0 : spec.observer_gain_per_s[u]);
    o.observer.contact_threshold_Nm(i) = static_cast<S>(spec.contact_threshold_Nm.at(u));
    o.observer.collision_threshold_Nm(i) = static_cast<S>(spec.collision_threshold_Nm.at(u));
    o.damping_Nms_per_rad(i) = static_cast<S>(spec.damping_Nms_per_rad.empty() ? std::sqrt(k * j) : spec.damping_Nms_per_rad[u]);
    o.stop_stiffness_Nm_per_rad(i) = static_cast<S>(spec.stop_stiffness_Nm_per_rad.empty() ? k : spec.stop_stiffness_Nm_per_rad[u]);
  }
  o.observer.period_s = static_cast<S>(period_s);
  o.reaction = reaction_of(spec.reaction);
  o.reflex_gain = static_cast<S>(spec.reflex_gain);
  return o;
}

}  // namespace fj::sim
