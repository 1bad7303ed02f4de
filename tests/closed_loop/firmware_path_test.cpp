// The firmware loop in closed loop through the simulated CAN bus, drives and link encoders:
// agreement with the direct path, realistic sensors, and every fault with its reaction.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "fj/control/nonadaptive_controller.hpp"
#include "fj/sim/builders.hpp"
#include "fj/sim/firmware_path.hpp"
#include "fj/sim/runner.hpp"

namespace fj::sim {
namespace {

namespace od = protocol::odrive;
using Arm = TwoLinkPlanarArm<double>;
using Ctrl = NonadaptiveController<Arm>;

Scenario scenario(const char* name, double duration_s) {
  Scenario s = load_scenario(resolve_scenario_path(name));
  s.duration_s = duration_s;
  return s;
}

double max_column_difference(const TraceTable& a, const TraceTable& b, const char* col) {
  const std::size_t ca = a.column(col), cb = b.column(col);
  double worst = 0;
  for (std::size_t r = 0; r < std::min(a.rows(), b.rows()); ++r)
    worst = std::max(worst, std::fabs(a.at(r, ca) - b.at(r, cb)));
  return worst;
}

// Ideal rig (ideal wire, 2^20-count link encoders, reported velocities). The firmware path sees
// the plant through the wire formats: motor angle as float32 rev behind a 100:1 gear (about
// 6e-8 rad at the joint), link angle in 2^20 counts (3e-6 rad), link velocity in 1e-3 rad/s
// steps, torque as float32. Measured on paper-case1 and -case2 over 5 s: max |e_l| difference
// 2.4e-6 and 1.9e-6 rad (the size of the link quantum), and the same number of k = 0 events.
// Bound: 2e-5 rad, ten times that, and far below the 0.05 rad the errors themselves reach.
// The loop's torque slew limit (which the direct path has not) is set to its loosest here, just
// below one torque limit per tick: the paper's cases start saturated.
TEST(FirmwarePath, WithIdealSensorsMatchesTheDirectPath) {
  for (const char* name : {"paper-case1", "paper-case2"}) {
    Scenario s = scenario(name, 5.0);
    s.hardware.loop_torque_slew_Nm_per_s = 0.999 * 50.0 / s.period_s;
    s.path = "direct";
    const RunResult direct = simulate(s);
    s.path = "firmware";
    const RunResult fw = simulate(s);
    ASSERT_FALSE(fw.summary["diverged"].get<bool>()) << fw.summary["diverged_reason"];
    ASSERT_EQ(direct.trace.rows(), fw.trace.rows());
    const double d1 = max_column_difference(direct.trace, fw.trace, "el_1");
    const double d2 = max_column_difference(direct.trace, fw.trace, "el_2");
    std::printf("%s: max |e_l| difference %.3g, %.3g rad; k=0 events %d vs %d\n", name, d1, d2,
                direct.summary["k_zero_events"].get<int>(), fw.summary["k_zero_events"].get<int>());
    EXPECT_LT(std::max(d1, d2), 2e-5) << name;
    EXPECT_EQ(fw.summary["firmware"]["frames_rejected"].get<int>(), 0);
    EXPECT_EQ(fw.summary["firmware"]["link_frames_lost"].get<int>(), 0);
    EXPECT_EQ(fw.summary["path"], "firmware");
  }
}

// Realistic sensors: 14-bit link encoders with 0.5 count noise and velocity estimated from
// positions, a serialised 1 Mbit/s bus and 1 ms of added latency (one tick). The paper cases
// still run to the end; the numbers are printed and quoted in docs/can/protocol.md's sibling
// docs/firmware_path.md.
TEST(FirmwarePath, WithQuantisedEncodersAndOneTickOfLatencyStillRunsThePaperCases) {
  for (const char* name : {"paper-case1", "paper-case2"}) {
    Scenario s = scenario(name, 20.0);
    s.path = "firmware";
    s.hardware.link_encoder_counts_per_rev = {16384, 16384};
    s.hardware.link_encoder_noise_counts = {0.5, 0.5};
    s.hardware.link_velocity = "estimated";
    s.hardware.bus_bitrate_bps = 1e6;
    s.hardware.bus_latency_us = 1000;
    const RunResult r = simulate(s);
    std::printf("%s realistic: diverged %d, rms e_l [%.4f, %.4f] rad, max tau [%.3g, %.3g] N m\n",
                name, r.summary["diverged"].get<bool>(), r.summary["rms_error_rad"][0].get<double>(),
                r.summary["rms_error_rad"][1].get<double>(), r.summary["max_abs_torque_Nm"][0].get<double>(),
                r.summary["max_abs_torque_Nm"][1].get<double>());
    EXPECT_FALSE(r.summary["diverged"].get<bool>()) << r.summary["diverged_reason"];
    EXPECT_EQ(r.trace.rows(), 20000u);
  }
}

// Random loss of 10 % of all frames with the default limits: the loop keeps running (10 ms of
// staleness: eleven losses in a row on one stream have probability 1e-11 per tick; heartbeat
// timeout 0.75 s: seven lost heartbeats in a row, 1e-7 per heartbeat), bridges each lost sample
// and counts the losses.
TEST(FirmwarePath, TenPercentFrameLossKeepsRunningWithTheLossesCounted) {
  Scenario s = scenario("paper-case1", 10.0);
  s.path = "firmware";
  s.hardware.bus_drop_probability = 0.1;
  const RunResult r = simulate(s);
  ASSERT_FALSE(r.summary["diverged"].get<bool>()) << r.summary["diverged_reason"];
  const auto& fw = r.summary["firmware"];
  const double dropped = fw["bus_frames_dropped"].get<double>();
  const double lost_link = fw["link_frames_lost"].get<double>();
  std::printf("10%% loss: dropped %.0f frames, link frames lost %.0f, rms e_l [%.4f, %.4f]\n", dropped,
              lost_link, r.summary["rms_error_rad"][0].get<double>(), r.summary["rms_error_rad"][1].get<double>());
  // 2 link encoders x 10 000 ticks at p = 0.1: 2000 expected, binomial sd 42.
  EXPECT_NEAR(lost_link, 2000, 5 * 42);
  EXPECT_GT(dropped, lost_link);
}

// Fault scenarios drive the firmware path tick by tick.
// The recovery tests restart the sinusoid at t = 0 after the arm hung limp: they opt out of the
// start-offset check (kNoStartCheck), whose refusal of that restart is tested on its own.
constexpr double kNoStartCheck = std::numeric_limits<double>::infinity();
struct Rig {
  explicit Rig(double max_start_offset_rad = 0.0, double start_blend_s = 0.0) : sc([&] {
    Scenario s = scenario("paper-case1", 1.0);
    s.path = "firmware";
    s.hardware.watchdog_timeout_us = 50'000;
    s.hardware.start_blend_s = start_blend_s;
    if (max_start_offset_rad > 0) s.hardware.max_start_offset_rad = {max_start_offset_rad, max_start_offset_rad};
    return s;
  }()) {}
  Scenario sc;
  Arm truth = build_model<Arm>(sc.model);
  Ctrl ctrl{truth, build_trajectory<double, 2>(sc.trajectory), build_tracking_gains<double, 2>(sc.controller), sc.period_s};
  FirmwarePath<Arm, Ctrl> path{sc, truth, ctrl};

  void step(int n = 1) {
    for (int i = 0; i < n; ++i) {
      path.tick();
      path.advance();
    }
  }
  LoopState state() { return path.loop().state(); }
  // Ticks until the loop reaches `s` (at most `limit`); returns the ticks taken or -1.
  int until(LoopState s, int limit) {
    for (int i = 0; i < limit; ++i) {
      if (state() == s) return i;
      step();
    }
    return state() == s ? limit : -1;
  }
};

TEST(FirmwarePathFaults, FeedbackStopsGivesSafeStopWithinTheConfiguredTicksAndZeroTorque) {
  Rig r;
  r.step(100);
  ASSERT_EQ(r.state(), LoopState::kRun);
  r.path.rig().encoder(0).stop();
  const int ticks = r.until(LoopState::kSafeStop, 50);
  ASSERT_GE(ticks, 0);
  // The frame published just before stop() still arrives; then stale_after_s = 10 ms = 10 ticks
  // of age are allowed, and the next tick (age 11) stops: at most 10 + 2 ticks after stop().
  EXPECT_LE(ticks, 10 + 2);
  EXPECT_GE(ticks, 10);  // and not before: the samples in between were bridged
  EXPECT_EQ(r.path.loop().latched_fault(), Fault::kFeedbackStale);
  r.step(2);
  EXPECT_EQ(r.path.loop().last_torque_Nm().norm(), 0.0);
  EXPECT_EQ(r.path.rig().drive(0).applied_motor_torque_Nm(), 0.0);
  EXPECT_EQ(r.path.rig().drive(1).applied_motor_torque_Nm(), 0.0);
  // Feedback back, resume on request.
  r.path.rig().encoder(0).start();
  r.step(2);
  r.path.loop().request_resume();
  r.step();
  EXPECT_EQ(r.state(), LoopState::kRun);
}

TEST(FirmwarePathFaults, DriveRebootIsAHeartbeatFaultAndRecoversOnRequest) {
  Rig r(kNoStartCheck);
  r.step(100);
  r.path.rig().drive(1).reboot();
  ASSERT_GE(r.until(LoopState::kFault, 1000), 0);  // heartbeat_timeout_s = 0.75 s
  EXPECT_EQ(r.path.loop().latched_fault(), Fault::kDriveHeartbeatLost);
  // The arm's holding brakes engage on the fault (as a real arm's do when its drives disarm),
  // and are released for the recovery.
  r.path.rig().set_brake(true);
  // The drive boots within boot_time (1 s); then recovery: Clear_Errors, wait, enable, run.
  r.step(1200);
  r.path.rig().set_brake(false);
  r.path.loop().request_recovery();
  ASSERT_GE(r.until(LoopState::kRun, 500), 0) << describe(r.state());
  EXPECT_TRUE(r.path.rig().drive(1).armed());
  r.step(500);
  EXPECT_EQ(r.state(), LoopState::kRun);
}

TEST(FirmwarePathFaults, AnArmThatSwungPastPiIsMeasuredMultiTurnAfterRecovery) {
  // Without brakes the frictionless arm hangs limp for 1.2 s and swings more than a turn; the
  // single-turn link encoder wraps, and the loop, which reads it in every state, unwraps it. So
  // after recovery the run restarts on the true multi-turn angle (no 2 pi deflection, no fault).
  // (With the start-offset check, the default, that restart is refused: the next test.)
  Rig r(kNoStartCheck);
  r.step(100);
  r.path.rig().drive(1).reboot();
  ASSERT_GE(r.until(LoopState::kFault, 1000), 0);
  r.step(1200);
  const auto& x = r.path.state();
  ASSERT_GT(x.ql_rad.cwiseAbs().maxCoeff(), M_PI);  // it did swing past the wrap
  EXPECT_LT((x.qm_rad - x.ql_rad).cwiseAbs().maxCoeff(), 0.5);  // the true deflection is small
  EXPECT_GE(r.path.loop().feedback().link_wraps(), 1u);
  r.path.loop().request_recovery();
  ASSERT_GE(r.until(LoopState::kRun, 500), 0) << describe(r.state());
  const auto& y = r.path.loop().last_measurement();
  EXPECT_LT((y.ql_rad - r.path.state().ql_rad).cwiseAbs().maxCoeff(), 0.05);  // within a tick's motion
  EXPECT_EQ(r.path.loop().latched_fault(), Fault::kNone);
}

// The same limp swing with the loop's default start-offset check (0.5 rad): the restart of the
// sinusoid at t = 0 would launch the law at an arm more than a turn away. It is refused at the
// run start with 204 and zero torque, counted, and refused again on every resume request while
// the arm stays there; the drives stay armed (a 2xx stop), nothing faults harder.
TEST(FirmwarePathFaults, ARestartFarFromTheArmIsRefusedWithZeroTorque) {
  Rig r;
  r.step(100);
  r.path.rig().drive(1).reboot();
  ASSERT_GE(r.until(LoopState::kFault, 1000), 0);
  r.step(1200);
  r.path.loop().request_recovery();
  ASSERT_GE(r.until(LoopState::kSafeStop, 500), 0) << describe(r.state());
  EXPECT_EQ(r.path.loop().latched_fault(), Fault::kReferenceFarFromArm);
  EXPECT_EQ(r.path.loop().stats().starts_refused, 1u);
  const auto run_ticks = r.path.loop().stats().run_ticks;
  r.step(5);
  EXPECT_EQ(r.path.loop().last_torque_Nm().norm(), 0.0);
  EXPECT_EQ(r.path.rig().drive(0).applied_motor_torque_Nm(), 0.0);
  EXPECT_EQ(r.path.rig().drive(1).applied_motor_torque_Nm(), 0.0);
  EXPECT_TRUE(r.path.rig().drive(0).armed() && r.path.rig().drive(1).armed());
  r.path.loop().request_resume();
  r.step(2);
  EXPECT_EQ(r.state(), LoopState::kSafeStop);
  EXPECT_EQ(r.path.loop().latched_fault(), Fault::kReferenceFarFromArm);
  EXPECT_EQ(r.path.loop().stats().starts_refused, 2u);
  EXPECT_EQ(r.path.loop().stats().run_ticks, run_ticks);  // the controller never stepped
}

// The same limp swing, with LoopOptions::start_blend_s: the restart begins at the arm's
// multi-turn angles and blends into the sinusoid over 4 s, so the start check passes and the
// arm is brought back onto the trajectory. Measured: worst link error over the 2 s after the
// blend 0.032 rad (the paper's nonadaptive law, whose error on this sinusoid is of that order).
TEST(FirmwarePathFaults, WithAStartBlendTheRestartBeginsAtTheArmAndRejoinsTheTrajectory) {
  Rig r(0.5, 4.0);
  r.step(100);
  r.path.rig().drive(1).reboot();
  ASSERT_GE(r.until(LoopState::kFault, 1000), 0);
  r.step(1200);
  ASSERT_GT(r.path.state().ql_rad.cwiseAbs().maxCoeff(), M_PI);
  r.path.loop().request_recovery();
  ASSERT_GE(r.until(LoopState::kRun, 500), 0) << describe(r.state());
  EXPECT_EQ(r.path.loop().stats().starts_refused, 0u);
  r.step(4000);  // the blend
  ASSERT_EQ(r.state(), LoopState::kRun) << describe(r.path.loop().latched_fault());
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    r.step();
    const auto& reference = r.path.loop().controller().last().desired;  // the trajectory by now
    worst = std::max(worst, (r.path.loop().last_measurement().ql_rad - reference.q_rad).cwiseAbs().maxCoeff());
  }
  std::printf("worst link error over 2 s after the blend: %.3g rad\n", worst);
  EXPECT_EQ(r.state(), LoopState::kRun);
  EXPECT_LT(worst, 0.1);
}

TEST(FirmwarePathFaults, BusOffIsAFaultThenRecovers) {
  Rig r(kNoStartCheck);
  r.step(100);
  // The firmware's endpoint is the first one attached.
  auto& fw = const_cast<SimCanEndpoint&>(r.path.bus().endpoint(0));
  ASSERT_EQ(fw.name(), "firmware");
  r.path.bus().set_bus_off(fw, true);
  r.step();
  EXPECT_EQ(r.state(), LoopState::kFault);
  EXPECT_EQ(r.path.loop().latched_fault(), Fault::kBusOff);
  r.step(10);
  r.path.loop().request_recovery();
  ASSERT_GE(r.until(LoopState::kRun, 500), 0) << describe(r.state());
  EXPECT_EQ(fw.bus_state(), hal::BusState::kErrorActive);
}

TEST(FirmwarePathFaults, ANanInAFrameIsRejectedAndTheLoopKeepsRunning) {
  Rig r;
  auto& intruder = r.path.bus().attach("intruder");
  r.step(100);
  hal::CanFrame f = *od::encode_encoder_estimates(0, {1.0f, 2.0f});
  const float nan = std::nanf("");
  std::memcpy(f.data.data() + 4, &nan, 4);
  ASSERT_EQ(intruder.send(f), hal::IoResult::kOk);
  r.step(5);
  EXPECT_EQ(r.state(), LoopState::kRun);
  EXPECT_EQ(r.path.loop().stats().frames_rejected, 1u);
  EXPECT_EQ(r.path.loop().reject_counters().of(protocol::RejectReason::kNonFinite), 1u);
  EXPECT_TRUE(r.path.loop().last_measurement().finite());
}

TEST(FirmwarePathFaults, WhenCommandsStopTheDriveWatchdogDisarmsTheMotor) {
  Rig r;
  r.step(100);
  ASSERT_TRUE(r.path.rig().drive(0).armed());
  // The firmware stops (no more ticks); the rig keeps going.
  for (int i = 0; i < 49; ++i) r.path.advance();
  EXPECT_TRUE(r.path.rig().drive(0).armed());  // 49 ms < 50 ms watchdog
  for (int i = 0; i < 3; ++i) r.path.advance();
  EXPECT_FALSE(r.path.rig().drive(0).armed());
  EXPECT_FALSE(r.path.rig().drive(1).armed());
  EXPECT_EQ(r.path.rig().applied_torque_Nm().norm(), 0.0);
}

}  // namespace
}  // namespace fj::sim
