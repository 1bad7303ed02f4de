#pragma once
// One simulated ODrive-like axis speaking CANSimple (docs/can/protocol.md) on a CAN endpoint.
//
// Behaviour (the subset of ODrive 0.5.x a torque-controlling host relies on):
//   - Boots into idle (axis_state 1) with no error. While booting (after reboot(), for
//     boot_time_us) it is silent and discards every received frame.
//   - Set_Axis_State 8 -> closed-loop control, only from an error-free axis (else it stays idle
//     and counts closed_loop_refused); the held torque restarts at 0. Set_Axis_State 1 (or 0,
//     "undefined", which ODrive treats as idle) -> idle. Any other state: this drive has no
//     calibration or position modes, so, as ODrive does for a request it cannot honour, it sets
//     kAxisErrorInvalidState and goes idle.
//   - Estop -> idle with kAxisErrorEstopRequested. Clear_Errors -> axis_error = 0, state
//     unchanged (re-enable with Set_Axis_State 8, as the recovery path of protocol.md says).
//   - Set_Input_Torque (motor side, Nm) is applied only in closed loop, clipped to
//     +-torque_limit_Nm (motor side), and held until the next command (zero-order hold). In
//     idle the applied torque is 0 and commands are counted as ignored.
//   - Command watchdog (watchdog_timeout_us > 0): in closed loop, if no accepted frame addressed
//     to this node arrives for watchdog_timeout_us, the axis disarms: torque 0, idle,
//     kAxisErrorWatchdogExpired. The check runs at each frame's arrival time and at every
//     process_rx() call, so the disarm happens at the first of those instants with
//     (t - last accepted frame) >= timeout: never before the timeout, and at most one
//     process_rx() interval after it (the rig calls it every plant substep).
//     Deviation from ODrive, on purpose: a frame that fails validation does not feed the
//     watchdog (a host streaming NaN torques must be disarmed, not kept alive).
//   - Heartbeat every heartbeat_period_us and Get_Encoder_Estimates every encoder_period_us,
//     cyclic from boot, in every state, from the motor state passed to publish_due() (joint-side
//     rad, converted by DriveConversion<double> to motor rev and rev/s, wire float precision).
//   - Frames addressed to this node that fail validation (wrong DLC, NaN/inf torque, RTR, an
//     axis state > 255, a command this drive does not implement) are counted by reason in
//     rx_counters() and never applied. Frames for other nodes are ignored without counting.
// Deterministic (no clock of its own: times come from the caller). Heap-free and exception-free,
// so the PIL image runs it on the target (tests/pil/src/pil_main.cpp) as well as the host.
#include <cstdint>
#include <limits>

#include "fj/config_status.hpp"
#include "fj/hal/can_bus.hpp"
#include "fj/protocol/drive_conversion.hpp"
#include "fj/protocol/odrive_cansimple.hpp"
#include "fj/protocol/reject_counters.hpp"

namespace fj::sim {

// axis_error bits this drive sets: ODrive 0.5.x Axis::Error values (firmware axis.hpp and the
// published odrive-interface.yaml), so a host that decodes real ODrive errors reads them right.
inline constexpr std::uint32_t kAxisErrorInvalidState = 0x0000'0001;  // ERROR_INVALID_STATE
inline constexpr std::uint32_t kAxisErrorWatchdogExpired =
    0x0000'0800;  // ..._WATCHDOG_TIMER_EXPIRED
inline constexpr std::uint32_t kAxisErrorEstopRequested = 0x0000'4000;  // ERROR_ESTOP_REQUESTED

struct SimDriveOptions {
  // Motor rev per joint rev (and the joint offset): joint-side rad <-> motor rev, joint-side
  // Nm = motor Nm * gear_ratio.
  protocol::DriveConversion<double> conversion{};
  // Motor side [Nm], > 0. ODrive clips to its torque limit the same way (controller.config).
  double torque_limit_Nm = std::numeric_limits<double>::infinity();
  std::uint32_t watchdog_timeout_us = 0;        // 0: off (ODrive's default)
  std::uint32_t heartbeat_period_us = 100'000;  // ODrive heartbeat_rate_ms default, 100 ms
  // protocol.md requires encoder_rate_ms = 1 (ODrive's own default is 10 ms) for a 1 kHz loop.
  std::uint32_t encoder_period_us = 1'000;
  // Silence after reboot(). Not a measured ODrive figure: it only has to exceed the host's
  // heartbeat timeout (a few heartbeat periods) for a reboot to be visible as heartbeat loss.
  std::uint32_t boot_time_us = 1'000'000;

  ConfigStatus validate() const;
};

struct SimDriveCounters {
  std::uint64_t heartbeats_sent = 0;
  std::uint64_t estimates_sent = 0;
  std::uint64_t estimates_not_finite = 0;  // plant state not representable: nothing sent
  std::uint64_t tx_refused = 0;            // the endpoint's send() returned kBusy / kError
  std::uint64_t torque_commands_applied = 0;
  std::uint64_t torque_commands_clipped = 0;  // applied, at the limit
  std::uint64_t torque_commands_ignored = 0;  // valid, but the axis was not in closed loop
  std::uint64_t closed_loop_refused = 0;      // Set_Axis_State 8 with an error set
  std::uint64_t watchdog_expiries = 0;
  std::uint64_t frames_discarded_booting = 0;
};

class SimDrive {
 public:
  // Talks on `can` (kept by reference; must outlive the drive) as CANSimple node `node_id`
  // (<= 0x3F). Booted and idle at `start_us`, first heartbeat and estimate due then. If
  // options.validate() fails or node_id > 0x3F, config_status() names the field and the drive
  // is inert: it sends nothing, never arms and leaves every received frame unread.
  SimDrive(hal::CanBus& can, std::uint8_t node_id, const SimDriveOptions& options,
           std::uint64_t start_us = 0);

  // Drains the endpoint: applies every frame addressed to this node in arrival order at its
  // arrival time (timestamp_ticks, microseconds), then runs the watchdog check at `now_us`.
  void process_rx(std::uint64_t now_us);

  // Sends the heartbeat and the encoder estimates if due at `now_us`, the latter from the
  // joint-side motor angle and velocity (the plant's q_m, dq_m). A period missed by a coarse
  // caller produces one frame, not a burst; the schedule stays on its grid.
  void publish_due(std::uint64_t now_us, double motor_angle_rad, double motor_velocity_rad_s);

  // ---- fault injection -------------------------------------------------------------------
  // Reboots now (the latest time seen by process_rx / publish_due): torque 0, idle, errors
  // cleared, silent for boot_time_us, then heartbeats resume.
  void reboot();
  // ORs `axis_error_bits` into axis_error; a nonzero error disarms an armed axis (idle,
  // torque 0), as any ODrive axis error does.
  void inject_error(std::uint32_t axis_error_bits);

  // ---- observation -----------------------------------------------------------------------
  const ConfigStatus& config_status() const { return config_; }
  std::uint8_t node_id() const { return node_id_; }
  protocol::odrive::AxisState axis_state() const { return axis_state_; }
  std::uint32_t axis_error() const { return axis_error_; }
  bool booting() const { return booting_; }
  bool armed() const { return axis_state_ == protocol::odrive::AxisState::kClosedLoopControl; }
  // What the motor applies now: motor side (clipped), and reflected to the joint.
  double applied_motor_torque_Nm() const { return armed() ? applied_motor_Nm_ : 0.0; }
  double applied_joint_torque_Nm() const {
    return applied_motor_torque_Nm() * options_.conversion.gear_ratio;
  }
  const protocol::RejectCounters& rx_counters() const { return rx_counters_; }
  const SimDriveCounters& counters() const { return counters_; }
  const SimDriveOptions& options() const { return options_; }

 private:
  void handle(const hal::CanFrame& f);
  void request_state(protocol::odrive::AxisState requested, std::uint64_t at_us);
  void check_watchdog(std::uint64_t at_us);
  void disarm();
  void observe_time(std::uint64_t now_us);
  void send(const hal::CanFrame& f);

  hal::CanBus* can_;
  std::uint8_t node_id_;
  SimDriveOptions options_;
  ConfigStatus config_;
  protocol::odrive::AxisState axis_state_ = protocol::odrive::AxisState::kIdle;
  std::uint32_t axis_error_ = 0;
  double applied_motor_Nm_ = 0.0;
  bool booting_ = false;
  std::uint64_t boot_done_us_ = 0;
  std::uint64_t now_us_ = 0;
  std::uint64_t last_fed_us_ = 0;
  std::uint64_t next_heartbeat_us_ = 0;
  std::uint64_t next_estimate_us_ = 0;
  protocol::RejectCounters rx_counters_;
  SimDriveCounters counters_;
};

}  // namespace fj::sim
