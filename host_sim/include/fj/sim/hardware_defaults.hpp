#pragma once
// The defaults of the scenario's `hardware` keys (docs/firmware_path.md): the ideal rig. The one
// place they live: HardwareSpec (scenario.hpp, the YAML parser) and HardwareParams
// (firmware_path_config.hpp, also built into the PIL image) both read them.
#include <cmath>

#include "fj/loop/loop_options.hpp"

namespace fj::sim {

namespace hardware_defaults {
inline constexpr double kGearRatio = 100.0;                   // motor rev per joint rev
inline constexpr double kLinkEncoderCountsPerRev = 1048576.0;  // 2^20
inline constexpr double kLoopTorqueLimit_Nm = 50.0;            // joint side
inline constexpr double kEstimatorBandwidth_rad_s = 250.0;
inline constexpr double kLoopTorqueSlew_Nm_per_s = 0.0;  // LoopOptions' default: derived
inline constexpr double kStaleAfter_s = 0.01;        // LoopOptions::stale_after_s
inline constexpr double kHeartbeatTimeout_s = 0.75;  // LoopOptions::heartbeat_timeout_s
inline constexpr double kSeed = 1.0;
// The drives' command watchdog (ODrive axis watchdog, CiA 402 RPDO timeout), when the scenario
// does not set one: twice the loop's staleness limit, so a loop that still reaches the drives
// always stops them first (zero torque after stale_after_s) and a bus that went silent stops
// them by themselves. Without it a drive holds its last torque through a silence: a 50 ms loss
// during a 50 N m command spun the paper's arm past 40 rad/s. A negative value means derived.
inline constexpr double kWatchdogStaleMultiple = 2.0;
inline double watchdog_timeout_us(double watchdog_us, double stale_after_s) {
  return watchdog_us >= 0 ? watchdog_us : std::round(kWatchdogStaleMultiple * stale_after_s * 1e6);
}
// CAN buses a firmware path may spread its joints over (hardware.bus_of_joint; one SocketCAN
// interface each on a real rig): four 1 Mbit/s classic buses carry a 7-joint arm at 1 kHz.
inline constexpr int kMaxBuses = 4;
// CiA 402 drives: rated torque 0x6076 (motor side; 0.5 N m is the loop's 50 N m joint limit
// through the default gear), so one per mille of target torque is 0.5 mN m at the motor,
// 0.05 N m at the joint; and a 17-bit motor encoder (4.8e-7 rad at the joint per count).
inline constexpr double kCia402RatedTorque_mNm = 500.0;
inline constexpr double kCia402CountsPerRev = 131072.0;  // 2^17
}  // namespace hardware_defaults

}  // namespace fj::sim
