// The firmware loop with CiA 402 servo drives (cyclic synchronous torque) in closed loop on the
// simulated bus: the paper's case against the same case on CANSimple drives, and the faults the
// CANopen drives raise (reboot, EMCY, RPDO timeout, a malformed PDO) with their recovery.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "fj/control/nonadaptive_controller.hpp"
#include "fj/sim/builders.hpp"
#include "fj/sim/firmware_path.hpp"
#include "fj/sim/runner.hpp"

namespace fj::sim {
namespace {

using Cia402Arm = TwoLinkPlanarArm<double>;
using Cia402Ctrl = NonadaptiveController<Cia402Arm>;

Scenario cia402_scenario(const char* name, double duration_s) {
  Scenario s = load_scenario(resolve_scenario_path(name));
  s.duration_s = duration_s;
  return s;
}

// What CiA 402 changes against CANSimple on the ideal wire: the target torque quantised to
// 0.05 N m at the joint, the motor angle to 2^17 counts per motor turn, and the motor feedback
// one period older (sampled at the SYNC of the previous tick). Measured on the paper's case over
// 20 s (link rms over the last 5 s): printed below and quoted in docs/drives.md.
TEST(Cia402Path, RunsThePaperCaseAndTracksAsTheCanSimpleDrivesDo) {
  const RunResult odrive = simulate(cia402_scenario("paper-case1", 20.0));
  const RunResult cia = simulate(cia402_scenario("paper-case1-cia402", 20.0));
  ASSERT_FALSE(cia.summary["diverged"].get<bool>()) << cia.summary["diverged_reason"];
  ASSERT_EQ(cia.trace.rows(), odrive.trace.rows());
  EXPECT_EQ(cia.summary["firmware"]["drive_protocol"], "cia402");
  EXPECT_EQ(odrive.summary["firmware"]["drive_protocol"], "odrive");
  EXPECT_EQ(cia.summary["firmware"]["frames_rejected"].get<int>(), 0);
  EXPECT_EQ(cia.summary["firmware"]["send_error"].get<int>(), 0);
  for (int j = 0; j < 2; ++j) {
    const double a = odrive.summary["rms_error_rad"][j].get<double>();
    const double b = cia.summary["rms_error_rad"][j].get<double>();
    std::printf("link %d rms over the window: CANSimple %.6g rad, CiA 402 %.6g rad (%+.2f %%)\n",
                j + 1, a, b, 100.0 * (b - a) / a);
    EXPECT_LT(std::fabs(b - a), 0.02 * a) << "link " << j + 1;  // measured -0.16 % and +0.08 %
  }
}

// Fault cases, tick by tick.
// The recovery tests restart the sinusoid at t = 0 after a drive was off and its link hung:
// they opt out of the start-offset check (tests/closed_loop/firmware_path_test.cpp tests it).
struct Cia402PathRig {
  explicit Cia402PathRig(bool start_check = true) : sc([&] {
    Scenario s = cia402_scenario("paper-case1-cia402", 1.0);
    s.hardware.watchdog_timeout_us = 50'000;  // the drives' RPDO timeout
    s.hardware.cia402_boot_tables.clear();     // the default tables, which write that timeout
    if (!start_check) s.hardware.max_start_offset_rad = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    return s;
  }()) {}
  Scenario sc;
  Cia402Arm truth = build_model<Cia402Arm>(sc.model);
  Cia402Ctrl ctrl{truth, build_trajectory<double, 2>(sc.trajectory),
                  build_tracking_gains<double, 2>(sc.controller), sc.period_s};
  FirmwarePath<Cia402Arm, Cia402Ctrl> path{sc, truth, ctrl};

  void step(int n = 1) {
    for (int i = 0; i < n; ++i) {
      path.tick();
      path.advance();
    }
  }
  LoopState state() { return path.loop().state(); }
  int until(LoopState s, int limit) {
    for (int i = 0; i < limit; ++i) {
      if (state() == s) return i;
      step();
    }
    return state() == s ? limit : -1;
  }
};

TEST(Cia402PathFaults, BootsThroughNmtAndTheStateMachineIntoOperationEnabled) {
  Cia402PathRig r;  // FirmwarePath's constructor boots to Run, or throws
  EXPECT_EQ(r.state(), LoopState::kRun);
  for (std::size_t j = 0; j < 2; ++j) {
    EXPECT_EQ(r.path.rig().cia402_drive(j).nmt_state(), protocol::cia402::NmtState::kOperational);
    EXPECT_TRUE(r.path.rig().cia402_drive(j).armed());
  }
  r.step(100);
  EXPECT_EQ(r.state(), LoopState::kRun);
  EXPECT_GT(r.path.rig().applied_torque_Nm().norm(), 0.0);
}

TEST(Cia402PathFaults, AnEmcyIsADriveFaultAndAFaultResetRecoversIt) {
  Cia402PathRig r;
  r.step(100);
  r.path.rig().cia402_drive(0).inject_error(0x2310);  // continuous over-current
  ASSERT_GE(r.until(LoopState::kFault, 10), 0);
  EXPECT_EQ(r.path.loop().latched_fault(), Fault::kDriveReportsError);
  EXPECT_EQ(r.path.rig().applied_torque_Nm()(0), 0.0);
  r.step(5);
  EXPECT_EQ(r.path.rig().cia402_drive(0).state(), protocol::cia402::State::kFault);
  r.path.rig().set_brake(true);
  r.path.loop().request_recovery();
  ASSERT_GE(r.until(LoopState::kRun, 500), 0) << describe(r.state());
  r.path.rig().set_brake(false);
  EXPECT_TRUE(r.path.rig().cia402_drive(0).armed());
  EXPECT_EQ(r.path.rig().cia402_drive(0).error_code(), 0u);
  r.step(200);
  EXPECT_EQ(r.state(), LoopState::kRun);
}

TEST(Cia402PathFaults, ARebootedDriveIsStartedAgainAndRecoversOnRequest) {
  Cia402PathRig r(false);
  r.step(100);
  r.path.rig().reboot_drive(1);
  ASSERT_GE(r.until(LoopState::kSafeStop, 20), 0);  // its TPDOs stop: stale after 10 ms
  EXPECT_EQ(r.path.loop().latched_fault(), Fault::kFeedbackStale);
  ASSERT_GE(r.until(LoopState::kFault, 1000), 0);  // no heartbeat for 0.75 s
  EXPECT_EQ(r.path.loop().latched_fault(), Fault::kDriveHeartbeatLost);
  r.path.rig().set_brake(true);
  r.step(1200);  // boots within 1 s: boot-up, pre-operational, and the firmware's NMT start
  EXPECT_EQ(r.path.rig().cia402_drive(1).nmt_state(), protocol::cia402::NmtState::kOperational);
  r.path.rig().set_brake(false);
  r.path.loop().request_recovery();
  ASSERT_GE(r.until(LoopState::kRun, 500), 0) << describe(r.state());
  EXPECT_TRUE(r.path.rig().cia402_drive(1).armed());
}

// Another master puts drive 1 into pre-operational: it leaves operation enabled (CiA 402's
// abort-connection reaction) and its PDOs stop. Stale feedback stops the run first (200); its
// heartbeat then says pre-operational, a drive no longer enabled, fault 306; the firmware starts
// it again (NMT) and recovery walks it back to operation enabled.
TEST(Cia402PathFaults, ADriveThatDropsOutOfOperationEnabledIsAFaultAndRecovers) {
  Cia402PathRig r;
  auto& other_master = r.path.bus().attach("other-master");
  r.step(100);
  ASSERT_EQ(other_master.send(protocol::cia402::encode_nmt(
                protocol::cia402::NmtCommand::kEnterPreOperational, 1)),
            hal::IoResult::kOk);
  ASSERT_GE(r.until(LoopState::kSafeStop, 20), 0);
  EXPECT_EQ(r.path.loop().latched_fault(), Fault::kFeedbackStale);
  EXPECT_FALSE(r.path.rig().cia402_drive(0).armed());
  ASSERT_GE(r.until(LoopState::kFault, 200), 0);  // the next heartbeat, within 100 ms
  EXPECT_EQ(r.path.loop().latched_fault(), Fault::kDriveLeftClosedLoop);
  r.path.rig().set_brake(true);
  r.step(100);
  EXPECT_EQ(r.path.rig().cia402_drive(0).nmt_state(), protocol::cia402::NmtState::kOperational);
  r.path.rig().set_brake(false);
  r.path.loop().request_recovery();
  ASSERT_GE(r.until(LoopState::kRun, 500), 0) << describe(r.state());
  EXPECT_TRUE(r.path.rig().cia402_drive(0).armed());
}

TEST(Cia402PathFaults, WhenTheFirmwareStopsTheRpdoTimeoutFaultsTheDrives) {
  Cia402PathRig r;
  r.step(100);
  for (int i = 0; i < 49; ++i) r.path.advance();  // no ticks: no RPDO, no SYNC
  EXPECT_TRUE(r.path.rig().cia402_drive(0).armed());
  for (int i = 0; i < 3; ++i) r.path.advance();
  for (std::size_t j = 0; j < 2; ++j) {
    EXPECT_FALSE(r.path.rig().cia402_drive(j).armed());
    EXPECT_EQ(r.path.rig().cia402_drive(j).error_code(), kEmcyRpdoTimeout);
  }
  EXPECT_EQ(r.path.rig().applied_torque_Nm().norm(), 0.0);
}

TEST(Cia402PathFaults, AMalformedPdoIsRejectedAndTheLoopKeepsRunning) {
  Cia402PathRig r;
  auto& intruder = r.path.bus().attach("intruder");
  r.step(100);
  ASSERT_EQ(intruder.send(malformed_encoder_estimates(1, DriveProtocol::kCia402)), hal::IoResult::kOk);
  r.step(5);
  EXPECT_EQ(r.state(), LoopState::kRun);
  EXPECT_EQ(r.path.loop().stats().frames_rejected, 1u);
  EXPECT_EQ(r.path.loop().reject_counters().of(protocol::RejectReason::kWrongDlc), 1u);
}

}  // namespace
}  // namespace fj::sim
