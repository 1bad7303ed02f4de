#pragma once
// The scenario's `hardware` section resolved to plain values, and from it the configuration of
// the firmware path (bus, rig, loop). Heap-free and exception-free: fj-sim builds it from the
// parsed YAML (firmware_path.hpp) and the PIL image from its generated constexpr scenario
// (tests/pil/gen_scenario_header.py writes a designated initializer with only the keys the YAML
// sets), so both run the same firmware configuration and the defaults live only here.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "fj/loop/delay_predictor.hpp"
#include "fj/loop/loop_options.hpp"
#include "fj/protocol/link_encoder_config.hpp"
#include "fj/sim/hardware_defaults.hpp"
#include "fj/sim/cia402_boot_tables.hpp"
#include "fj/sim/hardware_rig.hpp"
#include "fj/sim/sim_can_bus.hpp"

namespace fj::sim {

template <std::size_t N>
constexpr std::array<double, N> filled(double v) {
  std::array<double, N> a{};
  for (double& x : a) x = v;
  return a;
}

// Field for field the YAML's `hardware` keys (scenario.cpp validates them on the host).
template <std::size_t N>
struct HardwareParams {
  std::array<double, N> gear_ratio = filled<N>(hardware_defaults::kGearRatio);
  std::array<double, N> link_encoder_counts_per_rev =
      filled<N>(hardware_defaults::kLinkEncoderCountsPerRev);
  std::array<double, N> link_encoder_noise_counts = filled<N>(0.0);  // std dev [counts]
  VelocitySource link_velocity = VelocitySource::kReported;
  VelocitySource motor_velocity = VelocitySource::kReported;
  double estimator_bandwidth_rad_s = hardware_defaults::kEstimatorBandwidth_rad_s;
  double bus_bitrate_bps = 0.0;  // 0: ideal wire
  double bus_latency_us = 0.0;
  double bus_latency_jitter_us = 0.0;
  double bus_drop_probability = 0.0;
  double seed = hardware_defaults::kSeed;
  // 0: off (CiA 402: the drives' RPDO timeout); < 0: derived (hardware_defaults.hpp).
  double watchdog_timeout_us = -1.0;
  // The drives' protocol; CiA 402 drives take node ids 1..N and these scalings.
  DriveProtocol drive_protocol = DriveProtocol::kCanSimple;
  double cia402_rated_torque_mNm = hardware_defaults::kCia402RatedTorque_mNm;
  double cia402_counts_per_rev = hardware_defaults::kCia402CountsPerRev;
  bool cia402_sdo_boot = false;  // configure the drives by SDO at boot (cia402_boot_tables)
  std::array<double, N> loop_torque_limit_Nm = filled<N>(hardware_defaults::kLoopTorqueLimit_Nm);
  double loop_torque_slew_Nm_per_s = hardware_defaults::kLoopTorqueSlew_Nm_per_s;
  double stale_after_s = hardware_defaults::kStaleAfter_s;
  double heartbeat_timeout_s = hardware_defaults::kHeartbeatTimeout_s;
  // LoopOptions::max_deflection_rad; 0: derived by the loop from the torque limit and the
  // law's stiffness; infinity: off.
  std::array<double, N> max_deflection_rad = filled<N>(0.0);
  // LoopOptions::max_start_offset_rad (its default); infinity: off.
  std::array<double, N> max_start_offset_rad = filled<N>(kDefaultMaxStartOffset_rad);
  double start_blend_s = 0.0;  // LoopOptions::start_blend_s; 0: off
  // The bus of each joint (0 .. kMaxBuses-1, no gaps) and of the planner's waypoint stream.
  std::array<double, N> bus_of_joint = filled<N>(0.0);
  double planner_bus = 0.0;
  bool link_encoder_can_fd = false;   // link encoder states as CAN FD frames with BRS
  double bus_data_bitrate_bps = 0.0;  // their data phase; 0: bus_bitrate_bps
  // Transport-delay compensation (fj/loop/delay_predictor.hpp). The ages and the command delay
  // below 0 are derived from the protocol and the wire (firmware_path_config).
  DelayCompensation delay_compensation = DelayCompensation::kNone;
  double link_age_ticks = -1.0;
  double motor_age_ticks = -1.0;
  double command_delay_us = -1.0;
  double prediction_substeps = 4.0;

  // True for the wire StaticCanBus models: no serialisation, latency or loss.
  constexpr bool ideal_wire() const {
    return bus_bitrate_bps == 0.0 && bus_latency_us == 0.0 && bus_latency_jitter_us == 0.0 &&
           bus_drop_probability == 0.0;
  }
};

template <std::size_t N>
struct FirmwarePathConfig {
  SimCanBusOptions bus;
  HardwareRigOptions<N> rig;
  LoopOptions<double, N> loop;
  std::uint64_t period_us = 1000;
  // Joints over buses (the scenario's hardware.bus_of_joint): bus_count buses, each with the
  // options `bus` (its own seed: bus.seed + index).
  std::array<std::uint8_t, N> bus_of_joint{};
  std::uint8_t planner_bus = 0;
  std::size_t bus_count = 1;
  DelayOptions<double, static_cast<int>(N)> delay{};
};

// The transport delay the firmware path has, as DelayOptions: what a tick reads and when its
// command acts (hardware_rig.hpp's data flow).
//   - Link encoders and CANSimple drives publish at the end of a period. On the ideal wire the
//     tick at t reads the state at t (age 0); on a serialised wire the frames are on the bus
//     while the tick runs, and the next tick reads them (age 1).
//   - CiA 402: the drive answers the SYNC of tick t with the state it sampled there; the tick at
//     t has already drained the bus, so the motor state is one period old on any wire.
//   - The command: on the ideal wire it acts at once. On a serialised wire it acts at the first
//     plant substep after its frame has reached the drive. Measured on the simulated 1 Mbit/s
//     bus with CANSimple, two joints per bus (paper-case1 and iiwa14-four-buses): the first
//     joint's torque acts 300 us after the tick, the second's 500 us (each Set_Input_Torque
//     waits behind its drive's encoder frame: about 200 us per joint, one frame time of each),
//     scaled here by 1 Mbit/s over the bitrate, plus the wire's latency. CiA 402 drives apply the
//     torque at the SYNC, which follows every RPDO of its bus: all joints of a bus at the last
//     one's time. hardware.command_delay_us overrides it for every joint.
// Ages and delays below 0 in h are derived; others taken as given (clipped to the period).
inline constexpr double kSerialCommandDelayFirst_us = 300.0;   // at 1 Mbit/s
inline constexpr double kSerialCommandDelayPerJoint_us = 200.0;
template <std::size_t N>
DelayOptions<double, static_cast<int>(N)> derive_delay_options(const HardwareParams<N>& h, double period_s) {
  DelayOptions<double, static_cast<int>(N)> d;
  d.mode = h.delay_compensation;
  const bool ideal = h.ideal_wire();
  const bool cia402 = h.drive_protocol == DriveProtocol::kCia402;
  d.link_age_ticks = static_cast<std::uint32_t>(h.link_age_ticks >= 0 ? h.link_age_ticks : (ideal ? 0 : 1));
  d.motor_age_ticks =
      static_cast<std::uint32_t>(h.motor_age_ticks >= 0 ? h.motor_age_ticks : (ideal && !cia402 ? 0 : 1));
  const double scale = h.bus_bitrate_bps > 0 ? 1e6 / h.bus_bitrate_bps : 0.0;
  for (std::size_t j = 0; j < N; ++j) {
    // The joint's rank on its bus, and the bus's joint count.
    std::size_t rank = 0, on_bus = 0;
    for (std::size_t i = 0; i < N; ++i) {
      if (h.bus_of_joint[i] != h.bus_of_joint[j]) continue;
      if (i < j) ++rank;
      ++on_bus;
    }
    const double last = static_cast<double>(cia402 ? on_bus - 1 : rank);
    const double c_us = h.command_delay_us >= 0 ? h.command_delay_us
                        : ideal ? 0.0
                                : scale * (kSerialCommandDelayFirst_us + kSerialCommandDelayPerJoint_us * last) +
                                      h.bus_latency_us;
    d.command_delay_s(static_cast<int>(j)) = std::min(c_us * 1e-6, 0.999 * period_s);
  }
  d.substeps = static_cast<std::uint32_t>(h.prediction_substeps);
  return d;
}

// The period as a whole number of microseconds, or 0 if it is not one (the firmware path's
// clock counts microseconds).
constexpr std::uint64_t whole_period_us(double period_s) {
  const double us = period_s * 1e6;
  const double rounded = static_cast<double>(static_cast<std::uint64_t>(us + 0.5));
  return (us >= 1.0 && (us - rounded < 1e-6 && rounded - us < 1e-6))
             ? static_cast<std::uint64_t>(rounded)
             : 0;
}

// The loop options are in double (fj-sim's controller scalar); the PIL image casts them to its
// own. Check cfg.period_us != 0 and cfg.loop.validate() before use.
template <std::size_t N>
FirmwarePathConfig<N> firmware_path_config(const HardwareParams<N>& h, double period_s,
                                           int plant_substeps) {
  FirmwarePathConfig<N> c;
  c.period_us = whole_period_us(period_s);
  c.bus.seed = static_cast<std::uint64_t>(h.seed);
  c.bus.drop_probability = h.bus_drop_probability;
  c.bus.latency_us = static_cast<std::uint32_t>(h.bus_latency_us);
  c.bus.latency_jitter_us = static_cast<std::uint32_t>(h.bus_latency_jitter_us);
  c.bus.bitrate_bps = h.bus_bitrate_bps;
  c.bus.data_bitrate_bps = h.bus_data_bitrate_bps;

  for (std::size_t j = 0; j < N; ++j) {
    c.bus_of_joint[j] = static_cast<std::uint8_t>(h.bus_of_joint[j]);
    if (c.bus_of_joint[j] + 1u > c.bus_count) c.bus_count = c.bus_of_joint[j] + 1u;
  }
  c.planner_bus = static_cast<std::uint8_t>(h.planner_bus);

  c.rig.plant_substeps = static_cast<std::uint32_t>(plant_substeps);
  c.rig.drive_protocol = h.drive_protocol;
  for (std::size_t j = 0; j < N; ++j) {
    const auto cpr = static_cast<std::uint32_t>(h.link_encoder_counts_per_rev[j]);
    auto& enc = c.rig.layout.link_encoders[j];
    enc.node_id = static_cast<std::uint8_t>(protocol::link::kFirstNodeId + j);
    enc.counts_per_rev = cpr;
    enc.min_position_counts = 0;
    enc.max_position_counts = static_cast<std::int32_t>(cpr - 1);
    enc.zero_offset_counts = static_cast<std::int32_t>(cpr / 2);  // angles in [-pi, pi)
    // CANSimple nodes from 0; CANopen nodes from 1 (0 is not a node id there).
    c.rig.layout.drive_node_ids[j] =
        static_cast<std::uint8_t>(h.drive_protocol == DriveProtocol::kCia402 ? j + 1 : j);
    c.rig.cia402[j].torque.rated_torque_mNm = static_cast<std::uint32_t>(h.cia402_rated_torque_mNm);
    c.rig.cia402[j].encoder.counts_per_rev = static_cast<std::uint32_t>(h.cia402_counts_per_rev);
    c.rig.drives[j].conversion.gear_ratio = h.gear_ratio[j];
    c.rig.drives[j].watchdog_timeout_us =
        static_cast<std::uint32_t>(hardware_defaults::watchdog_timeout_us(h.watchdog_timeout_us, h.stale_after_s));
    c.rig.drives[j].encoder_period_us = static_cast<std::uint32_t>(c.period_us);
    c.rig.link_encoders[j].period_us = static_cast<std::uint32_t>(c.period_us);
    c.rig.link_encoders[j].noise_counts = h.link_encoder_noise_counts[j];
    c.rig.link_encoders[j].can_fd = h.link_encoder_can_fd;
    c.rig.link_encoders[j].seed = static_cast<std::uint64_t>(h.seed) * 1000 + j + 1;
    c.loop.drives[j] = c.rig.drives[j].conversion;
    c.loop.torque_limit_Nm(static_cast<int>(j)) = h.loop_torque_limit_Nm[j];
    c.loop.max_deflection_rad(static_cast<int>(j)) = h.max_deflection_rad[j];
    c.loop.max_start_offset_rad(static_cast<int>(j)) = h.max_start_offset_rad[j];
  }
  if (h.drive_protocol == DriveProtocol::kCia402 && h.cia402_sdo_boot) {
    c.rig.cia402_sdo_boot = true;
    c.rig.cia402_boot_tables = cia402_boot_tables(c.rig);
    c.rig.cia402_boot_timeouts = cia402_boot_timeouts(c.period_us, c.rig);
  }
  c.loop.period_s = period_s;
  c.loop.bus = c.rig.layout;
  c.loop.torque_slew_Nm_per_s.setConstant(h.loop_torque_slew_Nm_per_s);
  c.loop.stale_after_s = h.stale_after_s;
  c.loop.heartbeat_timeout_s = h.heartbeat_timeout_s;
  c.loop.start_blend_s = h.start_blend_s;
  c.loop.link_velocity = h.link_velocity;
  c.loop.motor_velocity = h.motor_velocity;
  c.loop.estimator_bandwidth_rad_s = h.estimator_bandwidth_rad_s;
  c.delay = derive_delay_options<N>(h, period_s);
  return c;
}

// The same loop options in the controller's scalar (the PIL image's float on the M4F): every
// real number rounded once from the double.
template <class T, std::size_t N>
LoopOptions<T, N> cast_loop_options(const LoopOptions<double, N>& d) {
  LoopOptions<T, N> o;
  o.period_s = static_cast<T>(d.period_s);
  o.bus = d.bus;
  for (std::size_t j = 0; j < N; ++j) {
    o.drives[j].gear_ratio = static_cast<T>(d.drives[j].gear_ratio);
    o.drives[j].joint_offset_rad = static_cast<T>(d.drives[j].joint_offset_rad);
  }
  o.stale_after_s = static_cast<T>(d.stale_after_s);
  o.heartbeat_timeout_s = static_cast<T>(d.heartbeat_timeout_s);
  o.enable_timeout_ticks = d.enable_timeout_ticks;
  o.enable_retry_ticks = d.enable_retry_ticks;
  o.max_missed_ticks = d.max_missed_ticks;
  o.auto_enable = d.auto_enable;
  o.torque_limit_Nm = d.torque_limit_Nm.template cast<T>();
  o.torque_slew_Nm_per_s = d.torque_slew_Nm_per_s.template cast<T>();
  o.max_deflection_rad = d.max_deflection_rad.template cast<T>();
  o.max_velocity_rad_s = d.max_velocity_rad_s.template cast<T>();
  o.max_start_offset_rad = d.max_start_offset_rad.template cast<T>();
  o.start_blend_s = static_cast<T>(d.start_blend_s);
  o.motor_velocity = d.motor_velocity;
  o.link_velocity = d.link_velocity;
  o.estimator_bandwidth_rad_s = static_cast<T>(d.estimator_bandwidth_rad_s);
  return o;
}

}  // namespace fj::sim
