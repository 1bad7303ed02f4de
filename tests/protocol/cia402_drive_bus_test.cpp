// The CiA 402 DriveBus: what the loop sends each tick for each request, and what it reads from
// the drives' PDOs, heartbeats and EMCYs (hal/backends/cia402/.../cia402_drive_bus.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "fj/hal/drive.hpp"
#include "fj/protocol/cia402.hpp"
#include "fj/protocol/cia402_drive_bus.hpp"
#include "fj/protocol/link_encoder_frame.hpp"

namespace fj::protocol::cia402 {
namespace {

using Bus2 = Cia402DriveBus<2>;
static_assert(hal::DriveBus<Bus2>);

Bus2 make_bus2() {
  DriveScaling s;
  s.torque.rated_torque_mNm = 2000;   // 1 per mille = 2 mN m
  s.encoder.counts_per_rev = 4096;
  return Bus2({1, 2}, {s, s});
}

struct Cia402Tick {
  hal::FrameBatch<Bus2::kMaxFramesPerTick> out;
  std::uint32_t refused = 0;
};

Cia402Tick cia402_transmit(Bus2& bus, const hal::DriveCommand<2>& cmd, Tick now) {
  Cia402Tick t;
  t.refused = bus.transmit(cmd, now, t.out);
  return t;
}

// The RPDO1 sent to `node` in a batch (asserts there is exactly one).
RxPdo1 cia402_rpdo_for(const Cia402Tick& t, std::uint8_t node) {
  int found = 0;
  RxPdo1 p;
  for (std::size_t i = 0; i < t.out.count; ++i) {
    if (t.out.frames[i].id != cob_id_rpdo1(node)) continue;
    ++found;
    p = *decode_rpdo1(t.out.frames[i]).get();
  }
  EXPECT_EQ(found, 1);
  return p;
}

void cia402_report(Bus2& bus, std::uint8_t node, State s, Tick now, std::int16_t torque = 0) {
  const auto rx = bus.receive(encode_tpdo1(node, {statusword_of(s), torque}), now);
  EXPECT_EQ(rx.kind, hal::DriveRxKind::kStatus);
}

TEST(Cia402DriveBus, EveryTickEndsWithOneSyncAfterAnRpdoPerDrive) {
  Bus2 bus = make_bus2();
  ASSERT_TRUE(bus.config_status().ok());
  const Cia402Tick t = cia402_transmit(bus, {}, 0);
  ASSERT_EQ(t.out.count, 3u);
  EXPECT_EQ(t.out.frames[0].id, cob_id_rpdo1(1));
  EXPECT_EQ(t.out.frames[1].id, cob_id_rpdo1(2));
  EXPECT_EQ(t.out.frames[2].id, kCobIdSync);
  EXPECT_EQ(t.out.frames[2].dlc, 0);
  EXPECT_EQ(cia402_rpdo_for(t, 1).controlword, kControlwordDisableVoltage);
}

TEST(Cia402DriveBus, APreOperationalDriveIsStartedAndTheStartIsRetried) {
  Bus2 bus = make_bus2();
  EXPECT_EQ(bus.receive(encode_heartbeat(1, NmtState::kBootUp), 0).kind, hal::DriveRxKind::kStatus);
  EXPECT_EQ(bus.status(0).value.state, hal::DriveState::kUnknown);
  Cia402Tick t = cia402_transmit(bus, {}, 1);
  ASSERT_EQ(t.out.count, 4u);
  const auto nmt = decode_nmt(t.out.frames[0]);
  ASSERT_TRUE(nmt.get());
  EXPECT_EQ(nmt.get()->command, NmtCommand::kStart);
  EXPECT_EQ(nmt.get()->node, 1);
  // Not repeated at once; again after kNmtRetryTicks while the drive stays pre-operational.
  (void)bus.receive(encode_heartbeat(1, NmtState::kPreOperational), 2);
  EXPECT_EQ(cia402_transmit(bus, {}, 2).out.count, 3u);
  EXPECT_EQ(cia402_transmit(bus, {}, 1 + Bus2::kNmtRetryTicks).out.count, 4u);
  // Operational: no more NMT.
  (void)bus.receive(encode_heartbeat(1, NmtState::kOperational), 60);
  EXPECT_EQ(cia402_transmit(bus, {}, 200).out.count, 3u);
}

TEST(Cia402DriveBus, EnableWalksTheStateMachineOneReportedStateAtATime) {
  Bus2 bus = make_bus2();
  hal::DriveCommand<2> enable;
  enable.enable = true;
  cia402_report(bus, 1, State::kSwitchOnDisabled, 0);
  EXPECT_EQ(bus.status(0).value.state, hal::DriveState::kDisabled);
  EXPECT_EQ(cia402_rpdo_for(cia402_transmit(bus, enable, 0), 1).controlword, kControlwordShutdown);
  // The request stays latched: later ticks without `enable` keep walking.
  cia402_report(bus, 1, State::kReadyToSwitchOn, 1);
  EXPECT_EQ(cia402_rpdo_for(cia402_transmit(bus, {}, 1), 1).controlword, kControlwordSwitchOn);
  cia402_report(bus, 1, State::kSwitchedOn, 2);
  EXPECT_EQ(cia402_rpdo_for(cia402_transmit(bus, {}, 2), 1).controlword, kControlwordEnableOperation);
  cia402_report(bus, 1, State::kOperationEnabled, 3);
  EXPECT_TRUE(bus.status(0).value.enabled());
  EXPECT_EQ(cia402_rpdo_for(cia402_transmit(bus, {}, 3), 1).controlword, kControlwordEnableOperation);
  // Disable: quick stop now, then disable voltage.
  hal::DriveCommand<2> disable;
  disable.disable = true;
  EXPECT_EQ(cia402_rpdo_for(cia402_transmit(bus, disable, 4), 1).controlword, kControlwordQuickStop);
  EXPECT_EQ(cia402_rpdo_for(cia402_transmit(bus, {}, 5), 1).controlword, kControlwordDisableVoltage);
}

TEST(Cia402DriveBus, TorqueIsSentInPerMilleOfRatedTorqueAndANonFiniteOneIsRefused) {
  Bus2 bus = make_bus2();
  hal::DriveCommand<2> cmd;
  cmd.send_torque = true;
  cmd.motor_torque_Nm = {0.5f, -1e9f};  // 250 per mille; far beyond range: saturated
  Cia402Tick t = cia402_transmit(bus, cmd, 0);
  EXPECT_EQ(t.refused, 0u);
  EXPECT_EQ(cia402_rpdo_for(t, 1).target_torque_permille, 250);
  EXPECT_EQ(cia402_rpdo_for(t, 2).target_torque_permille, -kMaxTorquePermille);
  cmd.motor_torque_Nm = {std::numeric_limits<float>::quiet_NaN(), 0.002f};
  t = cia402_transmit(bus, cmd, 1);
  EXPECT_EQ(t.refused, 1u);
  EXPECT_EQ(cia402_rpdo_for(t, 1).target_torque_permille, 0);  // never NaN on the wire
  EXPECT_EQ(cia402_rpdo_for(t, 2).target_torque_permille, 1);
}

TEST(Cia402DriveBus, FaultResetIsOneEdgeOfBitSeven) {
  Bus2 bus = make_bus2();
  cia402_report(bus, 1, State::kFault, 0);
  EXPECT_TRUE(bus.status(0).value.reports_error());
  hal::DriveCommand<2> reset;
  reset.clear_faults = true;
  EXPECT_EQ(cia402_rpdo_for(cia402_transmit(bus, reset, 1), 1).controlword, kControlwordFaultReset);
  // Asked again at once: bit 7 must fall first, so no reset this tick; the next one is an edge.
  EXPECT_EQ(cia402_rpdo_for(cia402_transmit(bus, reset, 2), 1).controlword, kControlwordDisableVoltage);
  EXPECT_EQ(cia402_rpdo_for(cia402_transmit(bus, reset, 3), 1).controlword, kControlwordFaultReset);
}

TEST(Cia402DriveBus, FeedbackIsScaledFromCountsAndCarriesTheTorqueActual) {
  Bus2 bus = make_bus2();
  cia402_report(bus, 2, State::kOperationEnabled, 7, -500);
  const auto rx = bus.receive(encode_tpdo2(2, {8192, -2048}), 7);
  EXPECT_EQ(rx.kind, hal::DriveRxKind::kFeedback);
  EXPECT_EQ(rx.joint, 1u);
  const auto& f = bus.feedback(1);
  ASSERT_TRUE(f.valid);
  EXPECT_EQ(f.tick, 7u);
  EXPECT_FLOAT_EQ(f.value.position_rev, 2.0f);
  EXPECT_FLOAT_EQ(f.value.velocity_rev_s, -0.5f);
  EXPECT_TRUE(f.value.has_torque);
  EXPECT_FLOAT_EQ(f.value.torque_Nm, -1.0f);
  EXPECT_FALSE(bus.feedback(0).valid);
}

TEST(Cia402DriveBus, EmcyErrorsStayUntilErrorResetAndAHeartbeatOtherThanOperationalIsNotEnabled) {
  Bus2 bus = make_bus2();
  cia402_report(bus, 1, State::kOperationEnabled, 0);
  Emcy e;
  e.error_code = 0x8250;
  (void)bus.receive(encode_emcy(1, e), 1);
  EXPECT_TRUE(bus.status(0).value.reports_error());
  EXPECT_EQ(bus.status(0).value.error_code, 0x8250u);
  cia402_report(bus, 1, State::kOperationEnabled, 2);
  EXPECT_TRUE(bus.status(0).value.reports_error());  // still: no error reset yet
  (void)bus.receive(encode_emcy(1, Emcy{}), 3);
  EXPECT_FALSE(bus.status(0).value.reports_error());
  (void)bus.receive(encode_heartbeat(1, NmtState::kBootUp), 4);  // rebooted
  EXPECT_FALSE(bus.status(0).value.enabled());
  EXPECT_EQ(bus.status(0).tick, 4u);
}

TEST(Cia402DriveBus, MalformedFramesOfItsIdsAreRejectedAndOthersAreNotMine) {
  Bus2 bus = make_bus2();
  hal::CanFrame short_tpdo = encode_tpdo2(1, {1, 1});
  short_tpdo.dlc = 7;
  const auto rx = bus.receive(short_tpdo, 0);
  EXPECT_EQ(rx.kind, hal::DriveRxKind::kRejected);
  EXPECT_EQ(rx.reason, RejectReason::kWrongDlc);
  EXPECT_FALSE(bus.feedback(0).valid);
  hal::CanFrame bad_state = encode_heartbeat(2, NmtState::kOperational);
  bad_state.data[0] = 0x33;
  EXPECT_EQ(bus.receive(bad_state, 0).reason, RejectReason::kOutOfRange);
  EXPECT_EQ(bus.receive(encode_tpdo1(3, {}), 0).kind, hal::DriveRxKind::kNotMine);  // node 3
  EXPECT_EQ(bus.receive(encode_nmt(NmtCommand::kStart, 0), 0).kind, hal::DriveRxKind::kOther);
}

TEST(Cia402DriveBus, ConfigurationAndIdsALinkEncoderMustNotUse) {
  DriveScaling s;
  EXPECT_FALSE(Bus2({0, 1}, {s, s}).config_status().ok());    // node 0 is not a CANopen node
  EXPECT_FALSE(Bus2({5, 5}, {s, s}).config_status().ok());
  DriveScaling no_rating;
  no_rating.torque.rated_torque_mNm = 0;
  EXPECT_STREQ(Bus2({1, 2}, {s, no_rating}).config_status().field, "cia402.rated_torque_mNm");
  const Bus2 bus = make_bus2();
  // A link encoder on node 0x38 sends on 0x701: node 1's heartbeat. 0x20 (0x401) is free.
  EXPECT_TRUE(bus.uses_id(link::state_can_id(0x38)));
  EXPECT_FALSE(bus.uses_id(link::state_can_id(0x20)));
  EXPECT_TRUE(bus.uses_id(kCobIdSync));
  EXPECT_TRUE(bus.uses_id(0x582));  // SDO of node 2
}

}  // namespace
}  // namespace fj::protocol::cia402
