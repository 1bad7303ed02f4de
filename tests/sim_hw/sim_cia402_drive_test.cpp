// SimCia402Drive: NMT and heartbeats, SYNC-paced RPDO application and TPDOs with scaled
// feedback, the CiA 402 state machine, torque scaling and clipping, faults and their reset, the
// RPDO timeout, malformed frames, reboot, the inert drive, no heap on the cyclic path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <numbers>
#include <vector>

#include "alloc_trap.hpp"
#include "fj/hal/can_bus.hpp"
#include "fj/protocol/cia402.hpp"
#include "fj/sim/sim_cia402_drive.hpp"

namespace fj::sim {
namespace {

namespace c4 = protocol::cia402;
using c4::NmtCommand;
using c4::NmtState;
using c4::State;
using protocol::RejectReason;

constexpr std::uint8_t kCia402SimNode = 5;

// Records what the drive sends (stamped with the bench's time) and serves queued frames.
class Cia402SimFakeBus final : public hal::CanBus {
 public:
  hal::IoResult send(const hal::CanFrame& frame) override {
    hal::CanFrame f = frame;
    f.timestamp_ticks = now_us;
    sent.push_back(f);
    return hal::IoResult::kOk;
  }
  hal::IoResult receive(hal::CanFrame& frame) override {
    if (rx.empty()) return hal::IoResult::kBusy;
    frame = rx.front();
    rx.pop_front();
    return hal::IoResult::kOk;
  }
  hal::BusState bus_state() const override { return hal::BusState::kErrorActive; }
  std::uint16_t tx_error_count() const override { return 0; }
  std::uint16_t rx_error_count() const override { return 0; }
  std::uint32_t rx_overrun_count() const override { return 0; }
  hal::IoResult request_bus_off_recovery() override { return hal::IoResult::kOk; }

  void push(hal::CanFrame f, std::uint64_t at_us) {
    f.timestamp_ticks = at_us;
    rx.push_back(f);
  }

  std::uint64_t now_us = 0;
  std::vector<hal::CanFrame> sent;
  std::deque<hal::CanFrame> rx;
};

std::vector<c4::TxPdo1> cia402_sim_tpdo1s(const std::vector<hal::CanFrame>& frames) {
  std::vector<c4::TxPdo1> out;
  for (const auto& f : frames)
    if (const auto d = c4::decode_tpdo1(f); d.ok()) out.push_back(*d.get());
  return out;
}

std::vector<c4::Emcy> cia402_sim_emcys(const std::vector<hal::CanFrame>& frames) {
  std::vector<c4::Emcy> out;
  for (const auto& f : frames)
    if (const auto d = c4::decode_emcy(f); d.ok()) out.push_back(*d.get());
  return out;
}

// One drive on the fake bus; the host's frames arrive at the bench's time t_us.
struct Cia402SimBench {
  explicit Cia402SimBench(const SimCia402DriveOptions& o = {}, std::uint8_t node = kCia402SimNode)
      : drive(bus, node, o) {}

  void deliver(const hal::CanFrame& f) {
    bus.now_us = t_us;
    bus.push(f, t_us);
    drive.process_rx(t_us);
  }
  void nmt(NmtCommand c, std::uint8_t node = kCia402SimNode) { deliver(c4::encode_nmt(c, node)); }
  void rpdo(std::uint16_t controlword, std::int16_t torque_permille = 0) {
    deliver(c4::encode_rpdo1(kCia402SimNode, {controlword, torque_permille}));
  }
  void sync() { deliver(*c4::encode_sync()); }
  void publish() {
    bus.now_us = t_us;
    drive.publish_due(t_us, motor_angle_rad, motor_velocity_rad_s);
  }
  // Runs to `until_us` in `step_us` steps (process, publish), as the rig does.
  void run_to(std::uint64_t until_us, std::uint64_t step_us = 1'000) {
    while (t_us < until_us) {
      t_us += step_us;
      bus.now_us = t_us;
      drive.process_rx(t_us);
      publish();
    }
  }
  std::vector<hal::CanFrame> take() {
    std::vector<hal::CanFrame> out;
    out.swap(bus.sent);
    return out;
  }
  // One host cycle 1 ms later: an RPDO1, then a SYNC; returns the TPDO1 that SYNC brought.
  c4::TxPdo1 cycle(std::uint16_t controlword, std::int16_t torque_permille = 0) {
    t_us += 1'000;
    take();
    rpdo(controlword, torque_permille);
    return sync_tpdo1();
  }
  c4::TxPdo1 sync_tpdo1() {
    sync();
    const auto p = cia402_sim_tpdo1s(take());
    EXPECT_EQ(p.size(), 1u);
    return p.empty() ? c4::TxPdo1{} : p[0];
  }
  // Booted, operational, walked to operation enabled with `torque_permille`.
  void enable(std::int16_t torque_permille = 0) {
    publish();
    nmt(NmtCommand::kStart);
    cycle(c4::kControlwordShutdown);
    cycle(c4::kControlwordSwitchOn);
    cycle(c4::kControlwordEnableOperation, torque_permille);
    EXPECT_EQ(drive.state(), State::kOperationEnabled);
    take();
  }

  Cia402SimFakeBus bus;
  SimCia402Drive drive;
  std::uint64_t t_us = 0;
  double motor_angle_rad = 0.0;
  double motor_velocity_rad_s = 0.0;
};

TEST(SimCia402Drive, BootsWithOneBootUpMessageThenPreOperationalHeartbeatsOnThePeriod) {
  Cia402SimBench b;
  EXPECT_EQ(b.drive.state(), State::kSwitchOnDisabled);
  EXPECT_EQ(b.drive.nmt_state(), NmtState::kPreOperational);
  EXPECT_EQ(b.drive.statusword(), 0x0250);  // switch on disabled, voltage enabled, remote
  b.publish();
  b.run_to(1'000'000);
  const auto frames = b.take();
  ASSERT_EQ(frames.size(), 11u);  // boot-up at 0, heartbeats at 100 ms .. 1 s
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto d = c4::decode_heartbeat(frames[i]);
    ASSERT_TRUE(d.ok());
    EXPECT_EQ(frames[i].id, 0x700u + kCia402SimNode);
    EXPECT_EQ(*d.get(), i == 0 ? NmtState::kBootUp : NmtState::kPreOperational);
    EXPECT_EQ(frames[i].timestamp_ticks, i * 100'000u);
  }
  EXPECT_EQ(b.drive.counters().bootups_sent, 1u);
  EXPECT_EQ(b.drive.counters().heartbeats_sent, 10u);
}

TEST(SimCia402Drive, SendsNoPdoBeforeNmtStartAndFollowsNmtStateChanges) {
  Cia402SimBench b;
  b.publish();
  b.take();
  b.rpdo(c4::kControlwordShutdown);
  b.sync();
  EXPECT_TRUE(b.take().empty());  // pre-operational: RPDO dropped, no TPDO
  EXPECT_EQ(b.drive.state(), State::kSwitchOnDisabled);
  EXPECT_EQ(b.drive.counters().rpdos_not_operational, 1u);
  EXPECT_EQ(b.drive.counters().syncs_handled, 0u);

  b.nmt(NmtCommand::kStart, kCia402SimNode + 1);  // another node's: ignored, not counted
  EXPECT_EQ(b.drive.nmt_state(), NmtState::kPreOperational);
  EXPECT_EQ(b.drive.rx_counters().accepted, 2u);
  b.nmt(NmtCommand::kStart, 0);  // all nodes
  EXPECT_EQ(b.drive.nmt_state(), NmtState::kOperational);
  b.run_to(100'000);
  auto hb = c4::decode_heartbeat(b.take().at(0));
  ASSERT_TRUE(hb.ok());
  EXPECT_EQ(*hb.get(), NmtState::kOperational);

  b.nmt(NmtCommand::kStop);
  b.sync();
  EXPECT_TRUE(b.take().empty());
  b.run_to(200'000);
  hb = c4::decode_heartbeat(b.take().at(0));
  EXPECT_EQ(*hb.get(), NmtState::kStopped);
  b.nmt(NmtCommand::kEnterPreOperational);
  EXPECT_EQ(b.drive.nmt_state(), NmtState::kPreOperational);
}

TEST(SimCia402Drive, EachSyncSendsTpdo1ThenTpdo2WithTheMotorStateInCounts) {
  SimCia402DriveOptions o;
  o.conversion.gear_ratio = -9.0;
  o.conversion.joint_offset_rad = 0.1;
  o.encoder_scale.counts_per_rev = 1u << 17;
  Cia402SimBench b(o);
  b.nmt(NmtCommand::kStart);
  b.motor_angle_rad = 0.987654321;
  b.motor_velocity_rad_s = -3.21;
  b.publish();
  b.take();
  b.sync();
  const auto frames = b.take();
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].id, 0x180u + kCia402SimNode);
  EXPECT_EQ(frames[1].id, 0x280u + kCia402SimNode);
  const auto p1 = c4::decode_tpdo1(frames[0]);
  const auto p2 = c4::decode_tpdo2(frames[1]);
  ASSERT_TRUE(p1.ok() && p2.ok());
  EXPECT_EQ(p1.get()->statusword, 0x0250);
  EXPECT_EQ(p1.get()->torque_actual_permille, 0);
  const double counts = (0.987654321 - 0.1) * -9.0 / (2.0 * std::numbers::pi) * 131072.0;
  const double counts_s = -3.21 * -9.0 / (2.0 * std::numbers::pi) * 131072.0;
  ASSERT_GT(std::abs(std::abs(counts - std::trunc(counts)) - 0.5), 0.01);  // not near a tie
  EXPECT_EQ(p2.get()->position_counts, static_cast<std::int32_t>(std::lround(counts)));
  EXPECT_EQ(p2.get()->velocity_counts_s, static_cast<std::int32_t>(std::lround(counts_s)));
  // The host's conversion back gives the plant's angle to one count.
  const float rev = o.encoder_scale.position_rev(p2.get()->position_counts);
  EXPECT_NEAR(o.conversion.joint_position_rad(rev), 0.987654321,
              2.0 * std::numbers::pi / 9.0 / 131072.0);

  // The next SYNC reports the state of the latest publish_due().
  b.motor_angle_rad = 0.1;
  b.motor_velocity_rad_s = 0.0;
  b.publish();
  b.sync();
  const auto again = b.take();
  ASSERT_EQ(again.size(), 2u);
  EXPECT_EQ(*c4::decode_tpdo2(again[1]).get(), (c4::TxPdo2{0, 0}));
  EXPECT_EQ(b.drive.counters().tpdo1_sent, 2u);
  EXPECT_EQ(b.drive.counters().tpdo2_sent, 2u);
}

TEST(SimCia402Drive, ControlwordWalkReachesOperationEnabledOneSyncPerStep) {
  Cia402SimBench b;
  b.publish();
  b.nmt(NmtCommand::kStart);
  b.t_us += 1'000;
  b.rpdo(c4::kControlwordShutdown);
  EXPECT_EQ(b.drive.state(), State::kSwitchOnDisabled);  // not before the SYNC
  EXPECT_EQ(b.sync_tpdo1().statusword, 0x0231);
  EXPECT_EQ(b.drive.state(), State::kReadyToSwitchOn);
  EXPECT_EQ(b.cycle(c4::kControlwordSwitchOn).statusword, 0x0233);
  EXPECT_EQ(b.drive.state(), State::kSwitchedOn);
  EXPECT_EQ(b.cycle(c4::kControlwordEnableOperation).statusword, 0x0237);
  EXPECT_TRUE(b.drive.armed());

  // 0x07 in operation enabled is disable operation; shutdown goes back to ready to switch on;
  // enable operation from there goes straight to operation enabled.
  EXPECT_EQ(c4::state_of(b.cycle(c4::kControlwordDisableOperation).statusword), State::kSwitchedOn);
  EXPECT_EQ(c4::state_of(b.cycle(c4::kControlwordEnableOperation).statusword),
            State::kOperationEnabled);
  EXPECT_EQ(c4::state_of(b.cycle(c4::kControlwordShutdown).statusword), State::kReadyToSwitchOn);
  EXPECT_EQ(c4::state_of(b.cycle(c4::kControlwordEnableOperation).statusword),
            State::kOperationEnabled);

  // The codec's host-side walk from switch on disabled takes one SYNC per transition.
  EXPECT_EQ(c4::state_of(b.cycle(c4::kControlwordDisableVoltage).statusword),
            State::kSwitchOnDisabled);
  State s = State::kSwitchOnDisabled;
  int syncs = 0;
  while (s != State::kOperationEnabled && syncs < 10) {
    s = c4::state_of(b.cycle(c4::controlword_toward_enabled(s)).statusword);
    ++syncs;
  }
  EXPECT_EQ(syncs, 3);
  EXPECT_EQ(b.drive.counters().syncs_handled, b.drive.counters().rpdos_applied);
}

TEST(SimCia402Drive, TorqueIsAppliedOnlyWhenEnabledScaledPerMilleClippedAndHeld) {
  SimCia402DriveOptions o;
  o.torque_scale.rated_torque_mNm = 1500;
  o.torque_limit_Nm = 2.0;
  o.conversion.gear_ratio = -9.0;
  Cia402SimBench b(o);
  b.publish();
  b.nmt(NmtCommand::kStart);
  b.cycle(c4::kControlwordShutdown, 500);
  b.cycle(c4::kControlwordSwitchOn, 500);
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), 0.0);
  EXPECT_EQ(b.drive.counters().torque_commands_ignored, 2u);

  EXPECT_EQ(b.cycle(c4::kControlwordEnableOperation, 500).torque_actual_permille, 500);
  EXPECT_DOUBLE_EQ(b.drive.applied_motor_torque_Nm(), 0.75);  // 500 x 1.5 mN*m
  EXPECT_DOUBLE_EQ(b.drive.applied_joint_torque_Nm(), -6.75);
  EXPECT_EQ(b.cycle(c4::kControlwordEnableOperation, -200).torque_actual_permille, -200);
  EXPECT_DOUBLE_EQ(b.drive.applied_motor_torque_Nm(), static_cast<double>(-0.3f));

  EXPECT_EQ(b.cycle(c4::kControlwordEnableOperation, 2000).torque_actual_permille, 1333);
  EXPECT_DOUBLE_EQ(b.drive.applied_motor_torque_Nm(), 2.0);  // 3 N*m asked, clipped
  b.cycle(c4::kControlwordEnableOperation, std::numeric_limits<std::int16_t>::min());
  EXPECT_DOUBLE_EQ(b.drive.applied_motor_torque_Nm(), -2.0);
  EXPECT_EQ(b.drive.counters().torque_commands_clipped, 2u);
  EXPECT_EQ(b.drive.counters().torque_commands_applied, 4u);

  for (int k = 0; k < 5; ++k) {  // SYNCs without RPDOs: zero-order hold
    b.t_us += 1'000;
    EXPECT_EQ(b.sync_tpdo1().torque_actual_permille, -1333);
  }
  EXPECT_DOUBLE_EQ(b.drive.applied_motor_torque_Nm(), -2.0);
  b.cycle(c4::kControlwordDisableOperation, 500);
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), 0.0);
  EXPECT_EQ(b.drive.applied_joint_torque_Nm(), 0.0);
}

TEST(SimCia402Drive, AnRpdoAfterASyncWaitsForTheNextSyncAndTheLatestWins) {
  Cia402SimBench b;
  b.enable(100);
  const double at_100 = b.drive.applied_motor_torque_Nm();
  EXPECT_EQ(at_100, static_cast<double>(0.1f));  // per mille -> N*m in float, as the codec
  b.t_us += 200;
  b.rpdo(c4::kControlwordEnableOperation, 300);
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), at_100);
  EXPECT_TRUE(b.take().empty());  // no SYNC, no TPDO
  b.t_us += 200;
  b.rpdo(c4::kControlwordEnableOperation, 400);
  b.t_us += 600;
  EXPECT_EQ(b.sync_tpdo1().torque_actual_permille, 400);
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), static_cast<double>(0.4f));
  EXPECT_EQ(b.drive.counters().rpdos_overwritten, 1u);
}

TEST(SimCia402Drive, QuickStopPassesThroughQuickStopActiveAndDisableVoltageSwitchesOff) {
  Cia402SimBench b;
  b.enable(200);
  const c4::TxPdo1 qs = b.cycle(c4::kControlwordQuickStop, 200);
  EXPECT_EQ(qs.statusword, 0x0217);  // quick stop active
  EXPECT_EQ(qs.torque_actual_permille, 0);
  EXPECT_EQ(b.drive.state(), State::kQuickStopActive);
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), 0.0);
  EXPECT_EQ(b.cycle(c4::kControlwordEnableOperation, 200).statusword, 0x0250);  // no way back
  EXPECT_EQ(b.cycle(c4::kControlwordEnableOperation, 200).statusword, 0x0250);

  // Disable voltage from each switched-on state; quick stop from ready / switched on.
  for (const std::uint16_t off : {c4::kControlwordDisableVoltage, c4::kControlwordQuickStop}) {
    b.cycle(c4::kControlwordShutdown);
    EXPECT_EQ(c4::state_of(b.cycle(off).statusword), State::kSwitchOnDisabled);
    b.cycle(c4::kControlwordShutdown);
    b.cycle(c4::kControlwordSwitchOn);
    EXPECT_EQ(c4::state_of(b.cycle(off).statusword), State::kSwitchOnDisabled);
  }
  b.cycle(c4::kControlwordShutdown);
  b.cycle(c4::kControlwordEnableOperation, 200);
  EXPECT_TRUE(b.drive.armed());
  EXPECT_EQ(c4::state_of(b.cycle(c4::kControlwordDisableVoltage, 200).statusword),
            State::kSwitchOnDisabled);
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), 0.0);
}

TEST(SimCia402Drive, InjectedErrorSendsEmcyFaultsAndOnlyAFaultResetEdgeClearsIt) {
  Cia402SimBench b;
  b.enable(500);
  b.drive.inject_error(0x2310);  // continuous over-current
  auto emcy = cia402_sim_emcys(b.take());
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(emcy[0].error_code, 0x2310);
  EXPECT_EQ(emcy[0].error_register, 0x03);  // generic | current
  EXPECT_EQ(b.drive.state(), State::kFaultReactionActive);
  EXPECT_EQ(b.drive.error_code(), 0x2310);
  EXPECT_FALSE(b.drive.armed());
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), 0.0);

  // Fault reaction active is reported once, ignoring the controlword, then fault.
  const c4::TxPdo1 reacting = b.cycle(c4::kControlwordFaultReset, 500);
  EXPECT_EQ(reacting.statusword, 0x021F);
  EXPECT_EQ(reacting.torque_actual_permille, 0);
  EXPECT_EQ(c4::state_of(b.cycle(c4::kControlwordFaultReset).statusword), State::kFault);
  // Bit 7 held set is no edge; other commands are ignored in fault.
  EXPECT_EQ(b.cycle(c4::kControlwordFaultReset).statusword, 0x0218);
  EXPECT_EQ(c4::state_of(b.cycle(c4::kControlwordEnableOperation, 500).statusword), State::kFault);
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), 0.0);
  b.drive.inject_error(0x4210);  // a further error: its EMCY, still fault
  EXPECT_EQ(cia402_sim_emcys(b.take()).at(0).error_code, 0x4210);
  EXPECT_EQ(b.drive.state(), State::kFault);

  b.t_us += 1'000;
  b.rpdo(c4::kControlwordFaultReset);
  b.sync();
  const auto frames = b.take();
  ASSERT_EQ(frames.size(), 3u);  // EMCY error reset, TPDO1, TPDO2
  const auto reset = c4::decode_emcy(frames[0]);
  ASSERT_TRUE(reset.ok());
  EXPECT_TRUE(reset.get()->is_error_reset());
  EXPECT_EQ(reset.get()->error_register, 0);
  EXPECT_EQ(c4::state_of(c4::decode_tpdo1(frames[1]).get()->statusword), State::kSwitchOnDisabled);
  EXPECT_EQ(b.drive.error_code(), 0);
  b.cycle(c4::kControlwordShutdown);
  b.cycle(c4::kControlwordEnableOperation, 100);
  EXPECT_TRUE(b.drive.armed());
  EXPECT_EQ(b.drive.counters().errors_raised, 2u);
}

TEST(SimCia402Drive, EmcyIsSentInPreOperationalAndSuppressedWhenStopped) {
  Cia402SimBench b;
  b.publish();
  b.take();
  b.drive.inject_error(0x3210);
  EXPECT_EQ(cia402_sim_emcys(b.take()).at(0).error_register, 0x05);  // generic | voltage
  b.nmt(NmtCommand::kStop);
  b.drive.inject_error(0x3210);
  EXPECT_TRUE(b.take().empty());
  EXPECT_EQ(b.drive.counters().emcy_suppressed, 1u);
  EXPECT_EQ(b.drive.counters().emcy_sent, 1u);
}

TEST(SimCia402Drive, RpdoTimeoutFaultsWithEmcy8250AndNotBefore) {
  SimCia402DriveOptions o;
  o.rpdo_timeout_us = 5'000;
  Cia402SimBench b(o);
  b.enable(100);
  for (int k = 0; k < 10; ++k) b.cycle(c4::kControlwordEnableOperation, 100);
  const std::uint64_t last_us = b.t_us;
  hal::CanFrame short_rpdo = c4::encode_rpdo1(kCia402SimNode, {0x0F, 100});
  short_rpdo.dlc = 3;  // refused frames are no sign of life
  for (int k = 1; k < 5; ++k) {
    b.t_us = last_us + 1'000u * static_cast<std::uint64_t>(k);
    b.deliver(short_rpdo);
    b.sync();
  }
  b.run_to(last_us + 4'900, 100);
  EXPECT_TRUE(b.drive.armed());
  b.take();
  b.run_to(last_us + 5'000, 100);
  EXPECT_FALSE(b.drive.armed());
  EXPECT_EQ(b.drive.state(), State::kFaultReactionActive);
  const auto emcy = cia402_sim_emcys(b.take());
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(emcy[0].error_code, kEmcyRpdoTimeout);
  EXPECT_EQ(emcy[0].error_register, 0x11);  // generic | communication
  EXPECT_EQ(b.drive.counters().rpdo_timeouts, 1u);
  EXPECT_EQ(c4::state_of(b.sync_tpdo1().statusword), State::kFaultReactionActive);
}

TEST(SimCia402Drive, RpdoTimeoutOffKeepsTheDriveEnabledWithoutRpdos) {
  Cia402SimBench b;
  b.enable(100);
  b.run_to(2'000'000, 10'000);
  EXPECT_TRUE(b.drive.armed());
}

TEST(SimCia402Drive, MalformedFramesForThisNodeAreCountedAndNeverApplied) {
  Cia402SimBench b;
  b.enable(100);
  const std::uint32_t accepted = b.drive.rx_counters().accepted;
  const hal::CanFrame good = c4::encode_rpdo1(kCia402SimNode, {0x00, 900});
  hal::CanFrame short_dlc = good, long_dlc = good, rtr = good, extended = good;
  short_dlc.dlc = 3;
  long_dlc.dlc = 8;
  rtr.flags = hal::kCanFlagRtr;
  extended.flags = hal::kCanFlagExtended;  // not CANopen's: ignored
  const hal::CanFrame other_node = c4::encode_rpdo1(kCia402SimNode + 1, {0x00, 900});
  hal::CanFrame sync_dlc2 = *c4::encode_sync();
  sync_dlc2.dlc = 2;
  hal::CanFrame sync_241 = *c4::encode_sync({1});
  sync_241.data[0] = 241;
  hal::CanFrame nmt_dlc1 = c4::encode_nmt(NmtCommand::kStop, kCia402SimNode);
  nmt_dlc1.dlc = 1;
  hal::CanFrame nmt_bad_command = nmt_dlc1;
  nmt_bad_command.dlc = 2;
  nmt_bad_command.data[0] = 0x03;
  hal::CanFrame nmt_node_200 = c4::encode_nmt(NmtCommand::kStop, 0);
  nmt_node_200.data[1] = 200;
  const hal::CanFrame own_tpdo1 = c4::encode_tpdo1(kCia402SimNode, {});  // a clashing node
  hal::CanFrame own_tpdo1_rtr = own_tpdo1;
  own_tpdo1_rtr.flags = hal::kCanFlagRtr;
  hal::CanFrame own_sdo_response = good;  // SDO requests are answered (sim_cia402_sdo_test.cpp)
  own_sdo_response.id = 0x580 + kCia402SimNode;
  own_sdo_response.dlc = 8;
  for (const hal::CanFrame& f :
       {short_dlc, long_dlc, rtr, extended, other_node, sync_dlc2, sync_241, nmt_dlc1,
        nmt_bad_command, nmt_node_200, own_tpdo1, own_tpdo1_rtr, own_sdo_response})
    b.deliver(f);
  EXPECT_TRUE(b.take().empty());  // none of them was a SYNC
  EXPECT_EQ(b.sync_tpdo1().statusword, 0x0237);
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), static_cast<double>(0.1f));
  EXPECT_EQ(b.drive.nmt_state(), NmtState::kOperational);
  const auto& c = b.drive.rx_counters();
  EXPECT_EQ(c.of(RejectReason::kWrongDlc), 4u);  // RPDO x2, SYNC, NMT
  EXPECT_EQ(c.of(RejectReason::kRtr), 2u);
  EXPECT_EQ(c.of(RejectReason::kOutOfRange), 3u);  // SYNC counter, NMT command, NMT node
  EXPECT_EQ(c.of(RejectReason::kUnknownId), 2u);
  EXPECT_EQ(c.total_rejected(), 11u);   // the extended and other-node frames are not ours
  EXPECT_EQ(c.accepted, accepted + 1);  // the SYNC
}

TEST(SimCia402Drive, RebootIsSilentForTheBootTimeThenBootsUpPreOperational) {
  SimCia402DriveOptions o;
  o.boot_time_us = 300'000;
  Cia402SimBench b(o);
  b.enable(300);
  b.drive.inject_error(0x5000);
  b.run_to(50'000);
  b.take();
  b.drive.reboot();  // at t = 50 ms
  EXPECT_TRUE(b.drive.booting());
  EXPECT_EQ(b.drive.state(), State::kNotReadyToSwitchOn);
  EXPECT_EQ(b.drive.nmt_state(), NmtState::kBootUp);
  EXPECT_EQ(b.drive.error_code(), 0);
  b.nmt(NmtCommand::kStart);  // lost: the drive is booting
  b.sync();
  b.run_to(349'000);
  EXPECT_TRUE(b.take().empty());
  EXPECT_EQ(b.drive.counters().frames_discarded_booting, 2u);
  b.run_to(350'000);
  EXPECT_FALSE(b.drive.booting());
  EXPECT_EQ(b.drive.state(), State::kSwitchOnDisabled);
  EXPECT_EQ(b.drive.nmt_state(), NmtState::kPreOperational);
  auto frames = b.take();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(*c4::decode_heartbeat(frames[0]).get(), NmtState::kBootUp);
  EXPECT_EQ(frames[0].timestamp_ticks, 350'000u);
  b.run_to(450'000);
  frames = b.take();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(*c4::decode_heartbeat(frames[0]).get(), NmtState::kPreOperational);

  // NMT reset node reboots at the frame's arrival.
  b.enable(300);
  b.nmt(NmtCommand::kResetNode);
  EXPECT_TRUE(b.drive.booting());
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), 0.0);
}

TEST(SimCia402Drive, LeavingOperationalSwitchesOffAndNothingStaleIsAppliedAfterRestart) {
  Cia402SimBench b;
  b.enable(300);
  b.t_us += 1'000;
  b.rpdo(c4::kControlwordEnableOperation, 500);  // pending when the NMT state changes
  b.nmt(NmtCommand::kEnterPreOperational);
  EXPECT_EQ(b.drive.state(), State::kSwitchOnDisabled);
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), 0.0);
  b.nmt(NmtCommand::kStart);
  EXPECT_EQ(c4::state_of(b.sync_tpdo1().statusword), State::kSwitchOnDisabled);
  EXPECT_EQ(b.drive.counters().rpdos_applied, 3u);  // the walk only
}

TEST(SimCia402Drive, InvalidOptionsOrNodeIdLeaveAnInertDrive) {
  auto check_inert = [](const SimCia402DriveOptions& o, std::uint8_t node, const char* field) {
    Cia402SimBench b(o, node);
    EXPECT_FALSE(b.drive.config_status().ok());
    EXPECT_STREQ(b.drive.config_status().field, field);
    EXPECT_EQ(b.drive.state(), State::kNotReadyToSwitchOn);
    b.publish();
    b.bus.push(c4::encode_nmt(NmtCommand::kStart, 0), 0);
    b.bus.push(c4::encode_rpdo1(node, {0x0F, 100}), 0);
    b.bus.push(*c4::encode_sync(), 0);
    b.run_to(200'000);
    b.drive.inject_error(0x1000);
    b.drive.reboot();
    b.run_to(2'000'000, 100'000);
    EXPECT_TRUE(b.bus.sent.empty());
    EXPECT_EQ(b.bus.rx.size(), 3u);  // left unread
    EXPECT_FALSE(b.drive.armed());
    EXPECT_EQ(b.drive.rx_counters().accepted, 0u);
  };
  SimCia402DriveOptions o;
  o.conversion.gear_ratio = 0.0;
  check_inert(o, kCia402SimNode, "drive.gear_ratio");
  o = {};
  o.torque_scale.rated_torque_mNm = 0;
  check_inert(o, kCia402SimNode, "cia402.rated_torque_mNm");
  o = {};
  o.encoder_scale.counts_per_rev = 0;
  check_inert(o, kCia402SimNode, "cia402.counts_per_rev");
  o = {};
  o.torque_limit_Nm = std::numeric_limits<double>::quiet_NaN();
  check_inert(o, kCia402SimNode, "drive.torque_limit_Nm");
  o = {};
  o.torque_limit_Nm = 0.0;
  check_inert(o, kCia402SimNode, "drive.torque_limit_Nm");
  check_inert({}, 0, "drive.node_id");
  check_inert({}, 128, "drive.node_id");
}

TEST(SimCia402Drive, CyclicProcessingAndPublishingDoNotAllocate) {
  SimCia402DriveOptions o;
  o.rpdo_timeout_us = 5'000;
  Cia402SimBench b(o);
  b.enable(100);
  b.bus.sent.reserve(4096);
  for (std::uint64_t k = 1; k <= 500; ++k) {
    b.bus.push(c4::encode_rpdo1(kCia402SimNode, {0x0F, 100}), b.t_us + k * 1'000);
    b.bus.push(*c4::encode_sync(), b.t_us + k * 1'000);
  }
  std::size_t allocations = 0;
  {
    const fj::test::NoHeapScope no_heap;
    for (std::uint64_t k = 1; k <= 500; ++k) {
      const std::uint64_t t = b.t_us + k * 1'000;
      b.drive.process_rx(t);
      b.drive.publish_due(t, 0.5, -1.0);
    }
    allocations = no_heap.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(b.drive.armed());
  EXPECT_EQ(b.drive.counters().tpdo1_sent, 503u);  // the walk's three and these 500
}

}  // namespace
}  // namespace fj::sim
