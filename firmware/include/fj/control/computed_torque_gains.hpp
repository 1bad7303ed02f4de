#pragma once
// Outer-loop gains of a computed-torque law: the commanded link acceleration is
//   v = q_ld'' - Kd e' - Kp e,   e = q_l - q_ld,
// so on the rigid model the error obeys e'' + Kd e' + Kp e = 0. Defaults: a critically damped
// 10 rad/s loop per joint (Kp = 100 I [1/s^2], Kd = 20 I [1/s]), well below the joint resonances
// of the Section 5 arm (about 35 and 58 rad/s with the default J and K).
#include "fj/config_status.hpp"
#include "fj/math/checks.hpp"
#include "fj/math/types.hpp"

namespace fj {

template <class T, int N>
struct ComputedTorqueGains {
  SquareMat<T, N> Kp = T(100) * SquareMat<T, N>::Identity();  // [1/s^2], SPD
  SquareMat<T, N> Kd = T(20) * SquareMat<T, N>::Identity();   // [1/s], SPD

  ConfigStatus validate() const {
    return first_error({check_spd(Kp, "gains.Kp"), check_spd(Kd, "gains.Kd")});
  }
};

}  // namespace fj
