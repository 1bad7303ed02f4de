// SimDrive: the axis state machine, torque only in closed loop and clipped, malformed frames
// rejected, the command watchdog, heartbeat and estimate rates, estimates through the gear.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "fj/protocol/odrive_cansimple.hpp"
#include "fj/sim/sim_can_bus.hpp"
#include "fj/sim/sim_drive.hpp"
#include "sim_hw_helpers.hpp"

namespace fj::sim {
namespace {

namespace odrive = protocol::odrive;
using fj::test::drain;
using fj::test::ideal_bus;
using odrive::AxisState;

constexpr std::uint8_t kNode = 3;

// A host endpoint and one drive on an ideal bus; the drive sees a motor at rest unless told.
struct DriveBench {
  explicit DriveBench(const SimDriveOptions& o)
      : bus(ideal_bus()), host(bus.attach("host")), drive(bus.attach("drive"), kNode, o) {}

  // Sends from the host now and lets the drive process it now.
  void command(const hal::CanFrame& f) {
    ASSERT_EQ(host.send(f), hal::IoResult::kOk);
    bus.advance_to(t_us);
    drive.process_rx(t_us);
  }
  void torque(float motor_Nm) { command(*odrive::encode_set_input_torque(kNode, motor_Nm)); }
  void request(AxisState s) { command(odrive::encode_set_axis_state(kNode, s)); }

  // Runs the drive to `until_us` in `step_us` steps (process, publish, deliver), as the rig
  // does; the host reads its queue every step into `inbox`.
  void run_to(std::uint64_t until_us, std::uint64_t step_us = 100) {
    while (t_us < until_us) {
      t_us += step_us;
      bus.advance_to(t_us);
      drive.process_rx(t_us);
      drive.publish_due(t_us, motor_angle_rad, motor_velocity_rad_s);
      bus.advance_to(t_us);
      collect();
    }
  }
  void collect() {
    for (const auto& f : drain(host)) inbox.push_back(f);
  }
  std::vector<hal::CanFrame> take_inbox() {
    collect();
    std::vector<hal::CanFrame> out;
    out.swap(inbox);
    return out;
  }

  // Heartbeats the host has received since the last call, oldest first.
  std::vector<odrive::Heartbeat> heartbeats() {
    std::vector<odrive::Heartbeat> out;
    for (const auto& f : take_inbox()) {
      if (odrive::cmd_of(f.id) != static_cast<std::uint8_t>(odrive::Cmd::kHeartbeat)) continue;
      const auto d = odrive::decode_heartbeat(f);
      EXPECT_TRUE(d.ok());
      if (d.ok()) out.push_back(*d.get());
    }
    return out;
  }

  SimCanBus bus;
  SimCanEndpoint& host;
  SimDrive drive;
  std::vector<hal::CanFrame> inbox;
  std::uint64_t t_us = 0;
  double motor_angle_rad = 0.0;
  double motor_velocity_rad_s = 0.0;
};

SimDriveOptions options_with_limit(double limit_Nm) {
  SimDriveOptions o;
  o.torque_limit_Nm = limit_Nm;
  return o;
}

TEST(SimDrive, BootsIdleEntersClosedLoopOnRequestAndReturnsToIdle) {
  DriveBench b(SimDriveOptions{});
  EXPECT_EQ(b.drive.axis_state(), AxisState::kIdle);
  b.run_to(0, 100);
  b.drive.publish_due(0, 0.0, 0.0);
  b.bus.advance_to(0);
  auto hb = b.heartbeats();
  ASSERT_EQ(hb.size(), 1u);
  EXPECT_EQ(hb[0].axis_state, AxisState::kIdle);
  EXPECT_EQ(hb[0].axis_error, 0u);

  b.request(AxisState::kClosedLoopControl);
  EXPECT_EQ(b.drive.axis_state(), AxisState::kClosedLoopControl);
  b.run_to(100'000);
  hb = b.heartbeats();
  ASSERT_EQ(hb.size(), 1u);
  EXPECT_EQ(hb[0].axis_state, AxisState::kClosedLoopControl);

  b.request(AxisState::kIdle);
  EXPECT_EQ(b.drive.axis_state(), AxisState::kIdle);
}

TEST(SimDrive, EstopDisarmsWithTheEstopErrorAndOnlyClearErrorsAllowsReEnabling) {
  DriveBench b(SimDriveOptions{});
  b.request(AxisState::kClosedLoopControl);
  b.torque(0.5f);
  ASSERT_DOUBLE_EQ(b.drive.applied_motor_torque_Nm(), 0.5);
  b.command(odrive::encode_estop(kNode));
  EXPECT_EQ(b.drive.axis_state(), AxisState::kIdle);
  EXPECT_EQ(b.drive.axis_error(), kAxisErrorEstopRequested);
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), 0.0);

  b.request(AxisState::kClosedLoopControl);  // refused while the error is set
  EXPECT_EQ(b.drive.axis_state(), AxisState::kIdle);
  EXPECT_EQ(b.drive.counters().closed_loop_refused, 1u);

  b.command(odrive::encode_clear_errors(kNode));
  EXPECT_EQ(b.drive.axis_error(), 0u);
  EXPECT_EQ(b.drive.axis_state(), AxisState::kIdle);  // clearing does not re-arm
  b.request(AxisState::kClosedLoopControl);
  EXPECT_EQ(b.drive.axis_state(), AxisState::kClosedLoopControl);
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), 0.0);  // the old command is not resumed
}

TEST(SimDrive, UnsupportedStateRequestSetsInvalidStateAndDisarms) {
  DriveBench b(SimDriveOptions{});
  b.request(AxisState::kClosedLoopControl);
  b.command(odrive::encode_set_axis_state(kNode, static_cast<AxisState>(3)));  // calibration
  EXPECT_EQ(b.drive.axis_state(), AxisState::kIdle);
  EXPECT_EQ(b.drive.axis_error(), kAxisErrorInvalidState);
}

TEST(SimDrive, InjectedErrorDisarmsAndIsReportedInTheHeartbeat) {
  DriveBench b(SimDriveOptions{});
  b.request(AxisState::kClosedLoopControl);
  b.torque(0.2f);
  b.drive.inject_error(0x40);  // ODrive ERROR_MOTOR_FAILED
  EXPECT_EQ(b.drive.axis_state(), AxisState::kIdle);
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), 0.0);
  b.heartbeats();
  b.run_to(100'000);
  const auto hb = b.heartbeats();
  ASSERT_EQ(hb.size(), 2u);  // the first publish (t = 100 us) and t = 100 ms
  for (const auto& h : hb) {
    EXPECT_EQ(h.axis_error, 0x40u);
    EXPECT_TRUE(h.reports_error());
  }
}

TEST(SimDrive, RebootIsSilentForTheBootTimeThenIdleWithoutErrors) {
  SimDriveOptions o;
  o.boot_time_us = 300'000;
  DriveBench b(o);
  b.request(AxisState::kClosedLoopControl);
  b.torque(0.3f);
  b.drive.inject_error(0x40);
  b.run_to(50'000);
  b.heartbeats();
  b.drive.reboot();  // at t = 50 ms
  EXPECT_TRUE(b.drive.booting());
  EXPECT_EQ(b.drive.axis_error(), 0u);
  b.request(AxisState::kClosedLoopControl);  // lost: the drive is booting
  b.run_to(349'900);
  EXPECT_TRUE(b.take_inbox().empty());
  EXPECT_EQ(b.drive.axis_state(), AxisState::kIdle);
  EXPECT_EQ(b.drive.counters().frames_discarded_booting, 1u);
  b.run_to(350'000);
  EXPECT_FALSE(b.drive.booting());
  const auto hb = b.heartbeats();
  ASSERT_EQ(hb.size(), 1u);
  EXPECT_EQ(hb[0].axis_state, AxisState::kIdle);
  EXPECT_EQ(hb[0].axis_error, 0u);
}

TEST(SimDrive, TorqueIsAppliedOnlyInClosedLoopClippedToTheLimitAndHeld) {
  SimDriveOptions o = options_with_limit(2.0);
  o.conversion.gear_ratio = -9.0;
  DriveBench b(o);
  b.torque(0.5f);
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), 0.0);
  EXPECT_EQ(b.drive.counters().torque_commands_ignored, 1u);

  b.request(AxisState::kClosedLoopControl);
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), 0.0);  // a fresh arm applies nothing yet
  b.torque(0.5f);
  EXPECT_DOUBLE_EQ(b.drive.applied_motor_torque_Nm(), 0.5);
  EXPECT_DOUBLE_EQ(b.drive.applied_joint_torque_Nm(), -4.5);  // through the gear
  b.torque(5.0f);
  EXPECT_DOUBLE_EQ(b.drive.applied_motor_torque_Nm(), 2.0);
  b.torque(-5.0f);
  EXPECT_DOUBLE_EQ(b.drive.applied_motor_torque_Nm(), -2.0);
  EXPECT_EQ(b.drive.counters().torque_commands_clipped, 2u);
  b.run_to(500'000);  // no new command, watchdog off: zero-order hold
  EXPECT_DOUBLE_EQ(b.drive.applied_motor_torque_Nm(), -2.0);
  b.request(AxisState::kIdle);
  EXPECT_EQ(b.drive.applied_joint_torque_Nm(), 0.0);
}

TEST(SimDrive, MalformedTorqueFramesAreRejectedCountedAndNeverApplied) {
  DriveBench b(SimDriveOptions{});
  b.request(AxisState::kClosedLoopControl);
  b.torque(0.25f);
  const hal::CanFrame good = *odrive::encode_set_input_torque(kNode, 0.25f);

  hal::CanFrame nan = good;
  protocol::put_f32_le<0>(nan.data, std::numeric_limits<float>::quiet_NaN());
  hal::CanFrame inf = good;
  protocol::put_f32_le<0>(inf.data, -std::numeric_limits<float>::infinity());
  hal::CanFrame short_dlc = good;
  short_dlc.dlc = 3;
  hal::CanFrame long_dlc = *odrive::encode_set_input_torque(kNode, 1.5f);
  long_dlc.dlc = 8;
  hal::CanFrame rtr = *odrive::encode_set_input_torque(kNode, 1.5f);
  rtr.flags = hal::kCanFlagRtr;
  hal::CanFrame other_node = *odrive::encode_set_input_torque(kNode + 1, 1.5f);
  for (const hal::CanFrame& f : {nan, inf, short_dlc, long_dlc, rtr, other_node}) b.command(f);

  EXPECT_DOUBLE_EQ(b.drive.applied_motor_torque_Nm(), 0.25);
  EXPECT_EQ(b.drive.axis_state(), AxisState::kClosedLoopControl);
  const auto& c = b.drive.rx_counters();
  EXPECT_EQ(c.of(protocol::RejectReason::kNonFinite), 2u);
  EXPECT_EQ(c.of(protocol::RejectReason::kWrongDlc), 2u);
  EXPECT_EQ(c.of(protocol::RejectReason::kRtr), 1u);
  EXPECT_EQ(c.total_rejected(), 5u);  // the other node's frame is not ours to count
  EXPECT_EQ(c.accepted, 2u);          // Set_Axis_State and the good torque
}

TEST(SimDrive, WatchdogDisarmsWhenCommandsStopForTheTimeoutAndNotBefore) {
  SimDriveOptions o;
  o.watchdog_timeout_us = 5'000;
  DriveBench b(o);
  b.request(AxisState::kClosedLoopControl);
  for (int k = 0; k < 10; ++k) {  // commands every 1 ms keep it armed
    b.torque(0.1f);
    b.run_to(b.t_us + 1'000);
  }
  b.torque(0.1f);  // the last command, at t = 10 ms
  const std::uint64_t last_us = b.t_us;
  // Frames that fail validation are not a sign of life.
  hal::CanFrame nan = *odrive::encode_set_input_torque(kNode, 0.1f);
  protocol::put_f32_le<0>(nan.data, std::numeric_limits<float>::quiet_NaN());
  b.run_to(last_us + 2'000);
  b.command(nan);
  b.run_to(last_us + 4'900);
  EXPECT_TRUE(b.drive.armed());
  EXPECT_DOUBLE_EQ(b.drive.applied_motor_torque_Nm(), static_cast<double>(0.1f));
  b.run_to(last_us + 5'000);
  EXPECT_FALSE(b.drive.armed());
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), 0.0);
  EXPECT_EQ(b.drive.axis_error(), kAxisErrorWatchdogExpired);
  EXPECT_EQ(b.drive.counters().watchdog_expiries, 1u);
}

TEST(SimDrive, WatchdogOffKeepsTheAxisArmedWithoutCommands) {
  DriveBench b(SimDriveOptions{});
  b.request(AxisState::kClosedLoopControl);
  b.run_to(2'000'000, 1'000);
  EXPECT_TRUE(b.drive.armed());
}

TEST(SimDrive, HeartbeatsAndEncoderEstimatesFollowTheirPeriods) {
  SimDriveOptions o;
  o.heartbeat_period_us = 100'000;
  o.encoder_period_us = 1'000;
  DriveBench b(o);
  b.drive.publish_due(0, 0.0, 0.0);
  b.run_to(1'000'000);
  std::vector<std::uint64_t> hb_us, est_us;
  for (const auto& f : b.take_inbox()) {
    if (odrive::cmd_of(f.id) == static_cast<std::uint8_t>(odrive::Cmd::kHeartbeat))
      hb_us.push_back(f.timestamp_ticks);
    if (odrive::cmd_of(f.id) == static_cast<std::uint8_t>(odrive::Cmd::kGetEncoderEstimates))
      est_us.push_back(f.timestamp_ticks);
    EXPECT_EQ(odrive::node_of(f.id), kNode);
  }
  ASSERT_EQ(hb_us.size(), 11u);  // t = 0, 100 ms, ..., 1 s
  ASSERT_EQ(est_us.size(), 1001u);
  for (std::size_t i = 0; i < hb_us.size(); ++i) EXPECT_EQ(hb_us[i], i * 100'000u);
  for (std::size_t i = 0; i < est_us.size(); ++i) EXPECT_EQ(est_us[i], i * 1'000u);
}

TEST(SimDrive, EncoderEstimatesAreThePlantMotorStateThroughTheConversionToFloatPrecision) {
  SimDriveOptions o;
  o.conversion.gear_ratio = -9.0;
  o.conversion.joint_offset_rad = 0.1;
  DriveBench b(o);
  const double qm_rad = 1.2345678901;
  const double dqm_rad_s = -3.21;
  b.drive.publish_due(0, qm_rad, dqm_rad_s);
  b.bus.advance_to(0);
  const auto frames = b.take_inbox();
  ASSERT_EQ(frames.size(), 2u);  // heartbeat, estimates
  const auto d = odrive::decode_encoder_estimates(frames[1]);
  ASSERT_TRUE(d.ok());
  const double rev_exact = (qm_rad - 0.1) * -9.0 / (2.0 * std::numbers::pi);
  const double rev_s_exact = dqm_rad_s * -9.0 / (2.0 * std::numbers::pi);
  // Float on the wire: within half an ulp of the exact motor-side value.
  EXPECT_LE(std::abs(static_cast<double>(d.get()->position_rev) - rev_exact),
            0.5 * std::abs(rev_exact) * 0x1.0p-23);
  EXPECT_LE(std::abs(static_cast<double>(d.get()->velocity_rev_s) - rev_s_exact),
            0.5 * std::abs(rev_s_exact) * 0x1.0p-23);
  // And the host's conversion back gives the plant's state to that precision.
  EXPECT_NEAR(o.conversion.joint_position_rad(d.get()->position_rev), qm_rad,
              std::abs(rev_exact) * 0x1.0p-24 * 2.0 * std::numbers::pi / 9.0 + 1e-15);
  EXPECT_NEAR(o.conversion.joint_velocity_rad_s(d.get()->velocity_rev_s), dqm_rad_s,
              std::abs(rev_s_exact) * 0x1.0p-24 * 2.0 * std::numbers::pi / 9.0 + 1e-15);
}

TEST(SimDrive, InvalidOptionsLeaveAnInertDrive) {
  SimCanBus bus(fj::test::ideal_bus());
  SimCanEndpoint& host = bus.attach("host");
  std::uint64_t t_us = 0;
  auto check_inert = [&](SimDrive& d, const char* field) {
    EXPECT_FALSE(d.config_status().ok());
    EXPECT_STREQ(d.config_status().field, field);
    t_us += 1000;
    d.publish_due(t_us, 0.1, 0.0);  // due for a valid drive: heartbeat and estimates
    bus.advance_to(t_us);
    // The host's closed-loop request must not arm it.
    ASSERT_EQ(host.send(odrive::encode_set_axis_state(d.node_id() & 0x3F,
                                                       odrive::AxisState::kClosedLoopControl)),
              hal::IoResult::kOk);
    bus.advance_to(t_us + 10);
    d.process_rx(t_us + 10);
    EXPECT_FALSE(d.armed());
    EXPECT_EQ(d.counters().heartbeats_sent, 0u);
    EXPECT_EQ(d.rx_counters().accepted, 0u);
  };
  SimDriveOptions o;
  o.conversion.gear_ratio = 0.0;
  SimDrive zero_gear(bus.attach("d"), kNode, o);
  check_inert(zero_gear, "drive.gear_ratio");
  o = SimDriveOptions{};
  o.torque_limit_Nm = -1.0;
  SimDrive negative_limit(bus.attach("e"), kNode, o);
  check_inert(negative_limit, "drive.torque_limit_Nm");
  SimDrive bad_node(bus.attach("f"), 0x40, SimDriveOptions{});
  check_inert(bad_node, "drive.node_id");
  hal::CanFrame f;
  EXPECT_EQ(host.receive(f), hal::IoResult::kBusy);  // none of them said anything
}

}  // namespace
}  // namespace fj::sim
