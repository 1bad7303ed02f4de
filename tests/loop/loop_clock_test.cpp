// The loop's clock is checked, its counters saturate, and its safety limits are on by default:
// a stuck or backward clock faults (307), a jump is an overrun, the deflection limit is derived
// from the torque limit and the law's stiffness, the slew limit limits, and an implausible
// velocity is rejected like a malformed frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "fj/control/adaptive_controller.hpp"
#include "loop_harness.hpp"

namespace fj {
namespace {

using namespace test_loop;  // NOLINT(google-build-using-namespace): the harness
namespace od = protocol::odrive;

TEST(LoopClock, AClockThatDoesNotAdvanceFaultsWithZeroTorqueAndDisablesTheDrives) {
  Harness h;
  h.run_until(LoopState::kRun);
  h.step();
  ASSERT_NE(h.loop.last_torque_Nm()(0), 0.0);
  h.publish();
  h.bus.clear_sent();
  h.loop.tick(h.now - 1);  // the same now as the previous tick
  EXPECT_EQ(h.loop.state(), LoopState::kFault);
  EXPECT_EQ(h.loop.latched_fault(), Fault::kClockNotAdvancing);
  EXPECT_EQ(h.loop.last_torque_Nm(), (Vec<double, 2>::Zero()));
  EXPECT_EQ(h.count_sent(od::Cmd::kEstop), 2);
  EXPECT_EQ(h.loop.stats().clock_not_advancing, 1u);
}

TEST(LoopClock, AClockThatGoesBackFaultsAndRecoveryWaitsForItToAdvance) {
  Harness h;
  h.run_until(LoopState::kRun);
  for (int i = 0; i < 200; ++i) h.step();
  ASSERT_EQ(h.loop.state(), LoopState::kRun);
  const Tick before = h.now;
  h.now -= 100;  // a badly extended counter stepping back
  h.step();
  EXPECT_EQ(h.loop.state(), LoopState::kFault);
  EXPECT_EQ(h.loop.latched_fault(), Fault::kClockNotAdvancing);
  // Stuck from here: recovery is not taken while the clock does not advance.
  h.loop.request_recovery();
  for (int i = 0; i < 3; ++i) {
    h.publish();
    h.loop.tick(h.now - 1);
    EXPECT_EQ(h.loop.state(), LoopState::kFault) << i;
  }
  EXPECT_EQ(h.loop.stats().clock_not_advancing, 4u);
  // Advancing again (below the time before the step back): the recovery goes ahead.
  h.run_until(LoopState::kRun, 400);
  EXPECT_LT(h.now, before);
  EXPECT_EQ(h.loop.latched_fault(), Fault::kNone);
}

TEST(LoopClock, AJumpBeyondTheMissedTickLimitIsAnOverrunInRun) {
  Harness h;
  ASSERT_EQ(h.opt.max_missed_ticks, 2u);
  h.run_until(LoopState::kRun);
  h.now += 2;  // two periods missed: counted, tolerated
  h.step();
  EXPECT_EQ(h.loop.state(), LoopState::kRun);
  EXPECT_EQ(h.loop.stats().missed_ticks, 2u);
  EXPECT_EQ(h.loop.stats().overruns, 0u);
  h.now += 3;
  h.step();
  EXPECT_EQ(h.loop.state(), LoopState::kSafeStop);
  EXPECT_EQ(h.loop.latched_fault(), Fault::kDeadlineOverrun);
  EXPECT_EQ(h.loop.stats().overruns, 1u);
}

// A jump of 2^32 + 1 periods (a 32-bit counter extended wrongly) is not truncated to one.
TEST(LoopClock, AJumpOfTwoToThe32PeriodsIsAnOverrunNotTruncated) {
  Harness h;
  h.run_until(LoopState::kRun);
  h.now += (Tick{1} << 32);
  h.step();
  EXPECT_EQ(h.loop.stats().overruns, 1u);
  EXPECT_EQ(h.loop.stats().missed_ticks, 0xFFFFFFFFu);  // saturated
  EXPECT_NE(h.loop.state(), LoopState::kRun);
}

TEST(LoopClock, CountersSaturate) {
  std::uint32_t c = 0xFFFFFFFEu;
  count(c);
  EXPECT_EQ(c, 0xFFFFFFFFu);
  count(c);
  EXPECT_EQ(c, 0xFFFFFFFFu);
  std::uint32_t d = 10;
  count_up(d, std::uint64_t{1} << 40);
  EXPECT_EQ(d, 0xFFFFFFFFu);
  std::uint32_t e = 10;
  count_up(e, 5);
  EXPECT_EQ(e, 15u);
}

// The run time the controller gets is exact (ticks and nanoseconds) at any run length.
TEST(LoopClock, TheControllersRunTimeIsExactTicks) {
  Harness h;
  h.run_until(LoopState::kRun);
  const Tick start = h.loop.run_start_tick();
  for (int i = 0; i < 5; ++i) h.step();
  const RunTime<double> t = h.loop.run_time(h.now - 1);
  EXPECT_TRUE(t.exact());
  EXPECT_EQ(t.ticks(), h.now - 1 - start);
  EXPECT_EQ(t.period_ns(), 1000000u);
}

TEST(LoopDefaults, AreFiniteAndLimit) {
  LoopOptions<double, 2> o = options();  // the defaults, with the harness's bus layout and gears
  ASSERT_TRUE(o.validate().ok()) << o.validate().field;
  for (const double period_s : {1e-3, 1e-2}) {  // 1 kHz and 100 Hz
    o.period_s = period_s;
    o.estimator_bandwidth_rad_s = 40;  // w T <= 0.5 at 100 Hz
    ASSERT_TRUE(o.validate().ok()) << period_s << " " << o.validate().field;
    for (int j = 0; j < 2; ++j) {
      EXPECT_TRUE(std::isfinite(o.max_velocity_rad_s(j)));
      // The slew limit allows less than the whole torque range per tick: 20 N m of 50.
      EXPECT_DOUBLE_EQ(o.effective_torque_slew_Nm_per_s()(j) * period_s, 20.0);
    }
  }
  // The deflection limit the loop derives: 3 torque_limit / K, K the law's.
  Harness h;
  ASSERT_TRUE(h.loop.config_status().ok());
  const Vec<double, 2> K = h.ctrl.nominal_stiffness_Nm_per_rad();
  for (int j = 0; j < 2; ++j) {
    EXPECT_TRUE(std::isfinite(h.loop.max_deflection_rad()(j)));
    EXPECT_DOUBLE_EQ(h.loop.max_deflection_rad()(j), 3.0 * 50.0 / K(j));
  }
}

TEST(LoopDefaults, TheDerivedDeflectionLimitCatchesAQuarterTurnEncoderJump) {
  Harness h;
  h.run_until(LoopState::kRun);
  h.step();
  h.link_count_offset = 1 << 18;  // a quarter turn: 1.57 rad, above 3 * 50 / 100 = 1.5 rad
  h.step();
  EXPECT_EQ(h.loop.state(), LoopState::kSafeStop);
  EXPECT_EQ(h.loop.latched_fault(), Fault::kDeflectionOutOfRange);
}

TEST(LoopDefaults, ALimitThatCannotWorkIsRefusedByName) {
  LoopOptions<double, 2> o = options();
  o.torque_slew_Nm_per_s.setConstant(1e5);  // 100 N m per tick against a 50 N m limit
  EXPECT_EQ(std::string(o.validate().field).rfind("loop.torque_slew_Nm_per_s", 0), 0u) << o.validate().field;
  o.torque_slew_Nm_per_s.setConstant(-1);
  EXPECT_EQ(std::string(o.validate().field).rfind("loop.torque_slew_Nm_per_s", 0), 0u) << o.validate().field;
  o = options();
  o.max_velocity_rad_s(1) = std::numeric_limits<double>::infinity();
  EXPECT_STREQ(o.validate().field, "loop.max_velocity_rad_s");
  o = options();
  o.enable_retry_ticks = o.enable_timeout_ticks + 1;
  EXPECT_EQ(std::string(o.validate().field).rfind("loop.enable_retry_ticks", 0), 0u) << o.validate().field;
}

// A law that starts knowing no stiffness (the paper's adaptive law from K^ = 0) gives the loop
// nothing to derive from: the configuration names the field.
TEST(LoopDefaults, NoStiffnessToDeriveFromIsRefused) {
  using Adaptive = AdaptiveController<Arm>;
  InitialEstimates<double, 2, Arm::kParams> none;
  Adaptive ctrl(paper_trajectory<double>(), TrackingGains<double, 2>(), AdaptationGains<double, 2, Arm::kParams>(),
                none, 1e-3);
  ASSERT_TRUE(ctrl.config_status().ok());
  test::FakeBus bus;
  LoopOptions<double, 2> o = options();
  Drives drives{o.bus.drive_node_ids};
  FirmwareLoop<Adaptive, Drives> loop(o, ctrl, drives, bus);
  EXPECT_EQ(std::string(loop.config_status().field).rfind("loop.max_deflection_rad", 0), 0u);
  o.max_deflection_rad.setConstant(1.1);
  FirmwareLoop<Adaptive, Drives> given(o, ctrl, drives, bus);
  EXPECT_TRUE(given.config_status().ok());
}

// One absurd drive velocity (628 rad/s at the joint) is rejected and counted, never used.
TEST(LoopDefaults, AnImplausibleDriveVelocityIsRejectedAndCounted) {
  Harness h;
  h.run_until(LoopState::kRun);
  h.step();
  const double dqm_before = h.loop.last_measurement().dqm_rad_s(0);
  h.feedback = false;
  const od::EncoderEstimates absurd{h.opt.drives[0].motor_position_rev(h.qm[0]), 1.0e4f};  // rev/s
  h.bus.push(*od::encode_encoder_estimates(h.opt.bus.drive_node_ids[0], absurd));
  h.step();
  EXPECT_EQ(h.loop.reject_counters().of(protocol::RejectReason::kImplausible), 1u);
  EXPECT_EQ(h.loop.last_measurement().dqm_rad_s(0), dqm_before);
}

TEST(LoopDefaults, AnImplausibleLinkVelocityIsRejectedAndCounted) {
  Harness h;
  h.run_until(LoopState::kRun);
  h.step();
  h.dql = {32.0, 0.0};  // 32 rad/s: above the 30 rad/s bound
  h.step();
  EXPECT_EQ(h.loop.reject_counters().of(protocol::RejectReason::kImplausible), 1u);
  EXPECT_NE(h.loop.last_measurement().dql_rad_s(0), 32.0);
}

}  // namespace
}  // namespace fj
