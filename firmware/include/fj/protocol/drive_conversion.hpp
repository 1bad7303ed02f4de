#pragma once
// Conversion between what an ODrive speaks (motor side: rev, rev/s, Nm at the motor shaft) and
// what the controller uses (joint side: the motor angle reflected through the gear, rad, rad/s,
// Nm). An ideal gear of ratio N (motor revolutions per joint revolution):
//   theta_rad   = 2 pi * position_rev / N + joint_offset_rad
//   dtheta_rad_s = 2 pi * velocity_rev_s / N
//   torque at the joint = N * torque at the motor     (Set_Input_Torque carries the latter)
// A negative N encodes a drive mounted so that the motor turns opposite to the joint.
// T is the controller's scalar (float on the MCU, double on the host); wire values are float.
#include <limits>
#include <numbers>

#include "fj/config_status.hpp"

namespace fj::protocol {

template <class T>
struct DriveConversion {
  T gear_ratio = T(1);        // motor rev per joint rev; finite, nonzero (sign: direction)
  T joint_offset_rad = T(0);  // joint-side motor angle when the drive reports 0 rev; finite

  constexpr ConfigStatus validate() const {
    if (!finite(gear_ratio)) return {ConfigError::kNonFinite, "drive.gear_ratio"};
    if (gear_ratio == T(0)) return {ConfigError::kZero, "drive.gear_ratio"};
    if (!finite(joint_offset_rad)) return {ConfigError::kNonFinite, "drive.joint_offset_rad"};
    return {};
  }

  constexpr T joint_position_rad(float position_rev) const {
    return static_cast<T>(position_rev) * kRadPerRev / gear_ratio + joint_offset_rad;
  }
  constexpr T joint_velocity_rad_s(float velocity_rev_s) const {
    return static_cast<T>(velocity_rev_s) * kRadPerRev / gear_ratio;
  }
  // The Set_Input_Torque value for a joint-side torque. An absurd torque beyond float range
  // becomes +-infinity (NaN stays NaN); encode_set_input_torque then refuses to send it.
  constexpr float motor_torque_Nm(T joint_side_Nm) const {
    return to_wire(joint_side_Nm / gear_ratio);
  }

  // Inverses, for the simulated drive.
  constexpr T joint_torque_Nm(float motor_side_Nm) const {
    return static_cast<T>(motor_side_Nm) * gear_ratio;
  }
  constexpr float motor_position_rev(T joint_side_rad) const {
    return to_wire((joint_side_rad - joint_offset_rad) * gear_ratio / kRadPerRev);
  }
  constexpr float motor_velocity_rev_s(T joint_side_rad_s) const {
    return to_wire(joint_side_rad_s * gear_ratio / kRadPerRev);
  }

 private:
  static constexpr T kRadPerRev = T(2) * std::numbers::pi_v<T>;
  static constexpr bool finite(T v) { return v == v && v - v == T(0); }  // NaN, +-inf fail
  // Narrowing to the wire's float without the undefined behaviour of an out-of-range cast.
  static constexpr float to_wire(T v) {
    constexpr T kMax = static_cast<T>(std::numeric_limits<float>::max());
    if (v > kMax) return std::numeric_limits<float>::infinity();
    if (v < -kMax) return -std::numeric_limits<float>::infinity();
    return static_cast<float>(v);  // in range, or NaN (NaN converts to NaN)
  }
};

}  // namespace fj::protocol
