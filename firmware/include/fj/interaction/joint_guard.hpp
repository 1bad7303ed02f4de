#pragma once
// Hand-guiding guards of a motor-side law: joint limits as virtual walls and a velocity limit,
// both on the motor angle theta (joint side, after the gear) so that they keep the law passive
// (docs/interaction.md, Hand-guiding). Per joint j, with theta_lo = lower + width and
// theta_hi = upper - width the start of each wall:
//   wall     w_j = -k_w (theta_j - theta_hi) - d_w theta'_j     while theta_j > theta_hi
//                  -k_w (theta_j - theta_lo) - d_w theta'_j     while theta_j < theta_lo
//   velocity v_j = -d_v (|theta'_j| - v_max) sign(theta'_j)      while |theta'_j| > v_max
// The wall spring is the gradient of W(theta) = sum 1/2 k_w (distance into the wall)^2
// (joint_guard_potential_J), its damper and the velocity term only take energy out:
// theta'^T (w + v) = -dW/dt - d_w theta'^2 [in a wall] - d_v (|theta'| - v_max)_+ |theta'| <= -dW/dt.
// So adding w + v to u adds W to the law's storage function and keeps S' <= 0.
// What the guards bound (steady state, a push tau_ext on the joint, gravity compensated):
//   - past a wall's start by tau_ext / k_w, so the wall holds pushes up to k_w * width before the
//     limit; the link stands off theta by the spring deflection tau_J / K;
//   - the motor speed at (tau_ext + d_v v_max) / (D + d_v) with D the law's damping, i.e.
//     above v_max by (tau_ext - D v_max) / (D + d_v) (0 if tau_ext <= D v_max).
// Allocation-free; no branches on data besides the per-joint comparisons.
#include <cmath>
#include <limits>

#include "fj/config_status.hpp"
#include "fj/math/checks.hpp"
#include "fj/math/types.hpp"

namespace fj {

template <class T, int N>
struct JointGuardOptions {
  // Joint limits on theta [rad]; +-infinity: no wall on that side (the defaults: no walls).
  Vec<T, N> lower_limit_rad = Vec<T, N>::Constant(-std::numeric_limits<T>::infinity());
  Vec<T, N> upper_limit_rad = Vec<T, N>::Constant(std::numeric_limits<T>::infinity());
  Vec<T, N> wall_width_rad = Vec<T, N>::Constant(T(0.1));         // the wall begins this far inside a limit; >= 0
  Vec<T, N> wall_stiffness_Nm_per_rad = Vec<T, N>::Zero();         // k_w; >= 0
  Vec<T, N> wall_damping_Nms_per_rad = Vec<T, N>::Zero();          // d_w inside a wall; >= 0
  // |theta'| limit [rad/s]; +infinity: none (the default). > 0.
  Vec<T, N> velocity_limit_rad_s = Vec<T, N>::Constant(std::numeric_limits<T>::infinity());
  Vec<T, N> velocity_damping_Nms_per_rad = Vec<T, N>::Zero();      // d_v above the limit; >= 0

  ConfigStatus validate() const {
    for (int j = 0; j < N; ++j) {
      const T lo = lower_limit_rad(j), hi = upper_limit_rad(j), w = wall_width_rad(j);
      if (std::isnan(lo) || lo == std::numeric_limits<T>::infinity())
        return {ConfigError::kOutOfRange, "guard.lower_limit_rad"};
      if (std::isnan(hi) || hi == -std::numeric_limits<T>::infinity())
        return {ConfigError::kOutOfRange, "guard.upper_limit_rad"};
      if (!(w >= T(0)) || !std::isfinite(w)) return {ConfigError::kOutOfRange, "guard.wall_width_rad"};
      // Both walls finite: their starts must not cross.
      if (std::isfinite(lo) && std::isfinite(hi) && !(lo + w < hi - w))
        return {ConfigError::kOutOfRange, "guard.upper_limit_rad (must exceed lower_limit_rad by 2 wall widths)"};
      if (!(velocity_limit_rad_s(j) > T(0))) return {ConfigError::kNotPositive, "guard.velocity_limit_rad_s"};
    }
    const auto non_negative = [](const Vec<T, N>& v) { return all_finite(v) && (v.array() >= T(0)).all(); };
    if (!non_negative(wall_stiffness_Nm_per_rad)) return {ConfigError::kOutOfRange, "guard.wall_stiffness_Nm_per_rad"};
    if (!non_negative(wall_damping_Nms_per_rad)) return {ConfigError::kOutOfRange, "guard.wall_damping_Nms_per_rad"};
    if (!non_negative(velocity_damping_Nms_per_rad))
      return {ConfigError::kOutOfRange, "guard.velocity_damping_Nms_per_rad"};
    return {};
  }
};

// How far theta_j is inside joint j's wall [rad]: > 0 past the upper wall's start, < 0 past the
// lower's, 0 between them.
template <class T, int N>
T joint_guard_penetration_rad(const JointGuardOptions<T, N>& o, int j, T theta) {
  const T hi = o.upper_limit_rad(j) - o.wall_width_rad(j);
  const T lo = o.lower_limit_rad(j) + o.wall_width_rad(j);
  if (theta > hi) return theta - hi;
  if (theta < lo) return theta - lo;
  return T(0);
}

// w + v of the header [N m], per joint.
template <class T, int N>
Vec<T, N> joint_guard_torque_Nm(const JointGuardOptions<T, N>& o, const Vec<T, N>& theta_rad,
                                const Vec<T, N>& dtheta_rad_s) {
  Vec<T, N> tau = Vec<T, N>::Zero();
  for (int j = 0; j < N; ++j) {
    const T x = joint_guard_penetration_rad(o, j, theta_rad(j));
    if (x != T(0)) tau(j) -= o.wall_stiffness_Nm_per_rad(j) * x + o.wall_damping_Nms_per_rad(j) * dtheta_rad_s(j);
    const T speed = std::abs(dtheta_rad_s(j));
    if (speed > o.velocity_limit_rad_s(j)) {
      const T excess = speed - o.velocity_limit_rad_s(j);
      tau(j) -= o.velocity_damping_Nms_per_rad(j) * (dtheta_rad_s(j) > T(0) ? excess : -excess);
    }
  }
  return tau;
}

// W(theta) of the header [J].
template <class T, int N>
T joint_guard_potential_J(const JointGuardOptions<T, N>& o, const Vec<T, N>& theta_rad) {
  T w = T(0);
  for (int j = 0; j < N; ++j) {
    const T x = joint_guard_penetration_rad(o, j, theta_rad(j));
    w += T(0.5) * o.wall_stiffness_Nm_per_rad(j) * x * x;
  }
  return w;
}

}  // namespace fj
