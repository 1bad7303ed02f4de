#pragma once
// Joint friction, per joint: Coulomb + Stribeck + viscous, with the sign function regularised,
//   tau_f(v) = (F_c + F_s exp(-(v / v_s)^2)) tanh(v / v_e) + D v            [N m]
// F_c the Coulomb (sliding) level, F_s the extra static friction at zero velocity (breakaway
// F_c + F_s), v_s the Stribeck velocity, D the viscous coefficient, v_e the smoothing velocity.
// Shared by the plant (host_sim/include/fj/sim/plant.hpp: the friction the arm has) and the
// laws' feed-forward (fj/control/model_based_law.hpp: the friction the model says it has),
// so the two cannot disagree about the shape.
//
// Contracts (docs/friction.md):
//   - dissipative: v tau_f(v) >= 0 for every v (each term has v's sign), so friction only
//     removes energy;
//   - regularisation: tanh is smooth, so RK4 integrates it; its slope at v = 0 is
//     (F_c + F_s) / v_e + D, a damper, stable under an RK4 step h while h (F_c + F_s) / (v_e J)
//     stays below 2.78 (RK4's real-axis stability limit), J the inertia it acts on;
//   - stick: a joint at rest under a constant torque |tau| < F_c + F_s settles at the creep
//     velocity v with tau_f(v) = tau, |v| <= v_e atanh(|tau| / (F_c + F_s)) (while |v| << v_s);
//     at half the breakaway torque 0.55 v_e.
// Allocation-free and exception-free; templated on the scalar (float on the M4F).
#include <cmath>

#include "fj/config_status.hpp"
#include "fj/math/checks.hpp"
#include "fj/math/types.hpp"

namespace fj {

template <class T, int N>
struct JointFriction {
  Vec<T, N> coulomb_Nm = Vec<T, N>::Zero();              // F_c >= 0
  Vec<T, N> stribeck_Nm = Vec<T, N>::Zero();             // F_s >= 0
  Vec<T, N> stribeck_velocity_rad_s = Vec<T, N>::Zero(); // v_s >= 0 (> 0 where F_s > 0)
  Vec<T, N> viscous_Nms_per_rad = Vec<T, N>::Zero();     // D >= 0
  // v_e: 1e-3 rad/s by default: at J = 0.05 kg m^2 (the paper arm's joint 2, the iiwa's wrist)
  // and 0.1 ms RK4 steps it allows F_c + F_s up to 1.25 N m (the scenario loader's margin, 2.5
  // of the 2.78 above), and creeps at most 0.55 mrad/s at half the breakaway torque.
  T smoothing_velocity_rad_s = T(1e-3);                  // v_e > 0

  bool any() const {
    return coulomb_Nm.maxCoeff() > T(0) || stribeck_Nm.maxCoeff() > T(0) ||
           viscous_Nms_per_rad.maxCoeff() > T(0);
  }

  // The breakaway torque F_c + F_s [N m].
  Vec<T, N> breakaway_Nm() const { return coulomb_Nm + stribeck_Nm; }

  // tau_f(v), the torque friction opposes the motion with (positive along v).
  Vec<T, N> torque_Nm(const Vec<T, N>& velocity_rad_s) const {
    Vec<T, N> f;
    for (int i = 0; i < N; ++i) {
      const T v = velocity_rad_s(i);
      T level = coulomb_Nm(i);
      if (stribeck_Nm(i) > T(0)) {
        const T x = v / stribeck_velocity_rad_s(i);
        level += stribeck_Nm(i) * std::exp(-x * x);
      }
      f(i) = level * std::tanh(v / smoothing_velocity_rad_s) + viscous_Nms_per_rad(i) * v;
    }
    return f;
  }

  ConfigStatus validate() const {
    bool stribeck_ok = all_finite(stribeck_velocity_rad_s) && stribeck_velocity_rad_s.minCoeff() >= T(0);
    for (int i = 0; i < N; ++i)
      stribeck_ok = stribeck_ok && !(stribeck_Nm(i) > T(0) && !(stribeck_velocity_rad_s(i) > T(0)));
    return first_error(
        {check_all_non_negative(coulomb_Nm, "friction.coulomb_Nm"),
         check_all_non_negative(stribeck_Nm, "friction.stribeck_Nm"),
         stribeck_ok ? ConfigStatus{}
                     : ConfigStatus{ConfigError::kOutOfRange, "friction.stribeck_velocity_rad_s"},
         check_all_non_negative(viscous_Nms_per_rad, "friction.viscous_Nms_per_rad"),
         check_finite_positive(smoothing_velocity_rad_s, "friction.smoothing_velocity_rad_s")});
  }
};

}  // namespace fj
