// The firmware loop against a scripted bus: bring-up, torque frames, faults and recovery,
// malformed frames, saturation, and no heap in tick().
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "alloc_trap.hpp"
#include "fake_bus.hpp"
#include "loop_harness.hpp"
#include "fj/control/nonadaptive_controller.hpp"
#include "fj/loop/firmware_loop.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/protocol/cia402_drive_bus.hpp"
#include "fj/protocol/odrive_drive_bus.hpp"
#include "fj/protocol/waypoint_frame.hpp"
#include "fj/trajectory/waypoint_assembler.hpp"

namespace fj {
namespace {

using namespace test_loop;  // NOLINT(google-build-using-namespace): the harness
namespace od = protocol::odrive;

TEST(FirmwareLoop, BringsUpTheDrivesAndSendsOneTorqueFramePerDrivePerTick) {
  Harness h;
  ASSERT_TRUE(h.loop.config_status().ok());
  h.run_until(LoopState::kRun);
  h.step();
  EXPECT_EQ(h.count_sent(od::Cmd::kSetInputTorque), 2);
  EXPECT_EQ(h.bus.sent_count(), 2u);
  // The torque on the wire is the controller's joint torque divided by the gear ratio.
  const auto t0 = od::decode_set_input_torque(h.bus.sent(0));
  ASSERT_TRUE(t0.ok());
  EXPECT_NEAR(static_cast<double>(*t0.get()) * 100.0, h.loop.last_torque_Nm()(0), 1e-4 * std::fabs(h.loop.last_torque_Nm()(0)));
  EXPECT_EQ(h.loop.stats().frames_rejected, 0u);
}

// A link frame that does not come is bridged: the controller gets the last reading moved on at
// its reported velocity, and the bridged samples are counted; the run goes on until the sample
// is older than stale_after_s (10 ms = 10 ticks), and stops on the tick after.
TEST(FirmwareLoop, ALostLinkSampleIsExtrapolatedAtItsVelocityUntilTheStaleLimit) {
  Harness h;
  ASSERT_EQ(h.opt.stale_after_ticks(), 10u);
  h.dql = {0.5, 0.0};
  h.run_until(LoopState::kRun);
  h.step();
  const double q_last = h.loop.last_measurement().ql_rad(0);
  ASSERT_EQ(h.loop.stats().bridged_samples, 0u);
  h.link_silent[0] = true;
  for (int age = 1; age <= 10; ++age) {
    h.step();
    ASSERT_EQ(h.loop.state(), LoopState::kRun) << age;
    EXPECT_NEAR(h.loop.last_measurement().ql_rad(0), q_last + age * 1e-3 * 0.5, 1e-12) << age;
    EXPECT_EQ(h.loop.stats().bridged_samples, static_cast<std::uint32_t>(age));
    EXPECT_EQ(h.loop.stats().max_bridged_age_ticks, static_cast<std::uint32_t>(age));
  }
  h.step();  // age 11
  EXPECT_EQ(h.loop.state(), LoopState::kSafeStop);
  EXPECT_EQ(h.loop.latched_fault(), Fault::kFeedbackStale);
}

// The deflection plausibility check looks at the samples as received: a bridged gap whose
// extrapolation moves the link far (here 30 rad/s for 10 ms: 0.3 rad, above the 0.2 rad limit)
// is not an encoder jump. The gap ends as stale feedback (200), not as 202.
TEST(FirmwareLoop, ABridgedGapIsNotMistakenForAnImplausibleDeflection) {
  LoopOptions<double, 2> o = options();
  o.max_deflection_rad.setConstant(0.2);
  Harness h(o);
  h.dql = {-30.0, 0.0};
  h.run_until(LoopState::kRun);
  h.step();
  ASSERT_EQ(h.loop.state(), LoopState::kRun);
  h.link_silent[0] = true;
  for (int age = 1; age <= 10; ++age) h.step();
  EXPECT_EQ(h.loop.state(), LoopState::kRun);
  const auto& y = h.loop.last_measurement();
  EXPECT_GT(std::fabs(y.qm_rad(0) - y.ql_rad(0)), 0.2);  // the extrapolated deflection
  h.step();
  EXPECT_EQ(h.loop.state(), LoopState::kSafeStop);
  EXPECT_EQ(h.loop.latched_fault(), Fault::kFeedbackStale);
}

// The limits are times: at 10 kHz the same 10 ms are 100 ticks, and the 0.75 s heartbeat timeout
// 7500 ticks; a limit below one period still allows one tick.
TEST(LoopOptions, TimeLimitsBecomeTicksOfThePeriod) {
  LoopOptions<double, 2> o = options();
  EXPECT_EQ(o.stale_after_ticks(), 10u);
  EXPECT_EQ(o.heartbeat_timeout_ticks(), 750u);
  o.period_s = 1e-4;
  EXPECT_EQ(o.stale_after_ticks(), 100u);
  EXPECT_EQ(o.heartbeat_timeout_ticks(), 7500u);
  o.stale_after_s = 2.5e-4;
  EXPECT_EQ(o.stale_after_ticks(), 3u);  // rounded up
  o.stale_after_s = 1e-5;
  EXPECT_EQ(o.stale_after_ticks(), 1u);
  LoopOptions<float, 2> f;  // float's quotients are not whole: 0.01f / 0.001f = 9.999999
  EXPECT_EQ(f.stale_after_ticks(), 10u);
  EXPECT_EQ(f.heartbeat_timeout_ticks(), 750u);
  f.period_s = 1e-4f;
  EXPECT_EQ(f.stale_after_ticks(), 100u);
  EXPECT_EQ(f.heartbeat_timeout_ticks(), 7500u);
  o.stale_after_s = 0;
  EXPECT_EQ(o.validate().error, ConfigError::kNotPositive);
  EXPECT_STREQ(o.validate().field, "loop.stale_after_s");
  o = options();
  o.heartbeat_timeout_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_STREQ(o.validate().field, "loop.heartbeat_timeout_s");
}

// A single-turn link encoder crossing its 0 / cpr - 1 wrap: the link angle stays continuous
// (multi-turn), and the crossings are counted. The reading is moved by a quarter turn at a time,
// past the wrap and back.
TEST(FirmwareLoop, ASingleTurnLinkEncoderIsUnwrappedAcrossTheWrap) {
  // The link alone moves by quarter turns here, a deflection the default limit refuses.
  LoopOptions<double, 2> o = options();
  o.max_deflection_rad.setConstant(std::numeric_limits<double>::infinity());
  Harness h(o);
  h.run_until(LoopState::kRun);
  h.step();
  const double q0 = h.loop.last_measurement().ql_rad(0);
  const std::int32_t quarter = 1 << 18;
  // 1.1 rad is at count 183 500 of 2^20: four quarter turns up cross the wrap once.
  for (int k = 1; k <= 4; ++k) {
    h.link_count_offset = k * quarter;
    h.step();
    EXPECT_NEAR(h.loop.last_measurement().ql_rad(0), q0 + k * M_PI / 2, 1e-5) << k;
  }
  EXPECT_EQ(h.loop.feedback().link_wraps(), 1u);
  // And back down to a quarter turn below the start: the wrap crossed down, then once more.
  for (int k = 3; k >= -1; --k) {
    h.link_count_offset = k * quarter;
    h.step();
    EXPECT_NEAR(h.loop.last_measurement().ql_rad(0), q0 + k * M_PI / 2, 1e-5) << k;
  }
  EXPECT_EQ(h.loop.feedback().link_wraps(), 3u);
  EXPECT_EQ(h.loop.state(), LoopState::kRun);
}

TEST(FirmwareLoop, StoppedFeedbackGivesSafeStopWithinTheStaleTicksAndZeroTorque) {
  Harness h;
  h.run_until(LoopState::kRun);
  h.step();
  h.feedback = false;
  int ticks = 0;
  while (h.loop.state() == LoopState::kRun && ticks < 50) {
    h.step();
    ++ticks;
  }
  EXPECT_EQ(h.loop.state(), LoopState::kSafeStop);
  EXPECT_EQ(h.loop.latched_fault(), Fault::kFeedbackStale);
  EXPECT_LE(ticks, static_cast<int>(h.opt.stale_after_ticks()) + 1);
  ASSERT_EQ(h.count_sent(od::Cmd::kSetInputTorque), 2);
  for (std::size_t i = 0; i < 2; ++i) EXPECT_EQ(*od::decode_set_input_torque(h.bus.sent(i)).get(), 0.0f);
  // Feedback back and a resume request: the run restarts.
  h.feedback = true;
  h.step();
  EXPECT_EQ(h.loop.state(), LoopState::kSafeStop);
  h.loop.request_resume();
  h.step();
  EXPECT_EQ(h.loop.state(), LoopState::kRun);
}

TEST(FirmwareLoop, HeartbeatLossIsAFaultWithEstopAndRecoveryClearsErrors) {
  Harness h;
  h.run_until(LoopState::kRun);
  h.heartbeats = false;
  h.run_until(LoopState::kFault, 800);  // heartbeat_timeout_s = 0.75 s
  EXPECT_EQ(h.loop.latched_fault(), Fault::kDriveHeartbeatLost);
  h.heartbeats = true;
  h.step();
  h.loop.request_recovery();
  h.step();
  EXPECT_EQ(h.count_sent(od::Cmd::kClearErrors), 2);
  h.run_until(LoopState::kRun);
}

TEST(FirmwareLoop, DriveErrorAndBusOffAreFaultsAndRecover) {
  Harness h;
  h.run_until(LoopState::kRun);
  h.axis_error[1] = 0x100;
  h.run_until(LoopState::kFault, 20);
  EXPECT_EQ(h.loop.latched_fault(), Fault::kDriveReportsError);
  EXPECT_EQ(h.count_sent(od::Cmd::kEstop), 2);  // sent in the tick that latched the fault
  h.loop.request_recovery();
  h.step();
  h.run_until(LoopState::kRun);

  h.bus.set_state(hal::BusState::kBusOff);
  h.step();
  EXPECT_EQ(h.loop.state(), LoopState::kFault);
  EXPECT_EQ(h.loop.latched_fault(), Fault::kBusOff);
  h.loop.request_recovery();
  h.step();
  EXPECT_EQ(h.bus.recovery_requests, 1);
  h.run_until(LoopState::kRun);
}

TEST(FirmwareLoop, MalformedFramesAreRejectedCountedAndNeverUsed) {
  Harness h;
  h.run_until(LoopState::kRun);
  const double ql_before = h.loop.last_measurement().qm_rad(0);
  hal::CanFrame nan_frame = *od::encode_encoder_estimates(0, {1.0f, 0.0f});
  const float nan = std::nanf("");
  std::memcpy(nan_frame.data.data(), &nan, 4);
  h.feedback = false;  // only the bad frame this tick
  h.bus.push(nan_frame);
  hal::CanFrame short_frame = nan_frame;
  short_frame.dlc = 7;
  h.bus.push(short_frame);
  h.step();
  EXPECT_EQ(h.loop.stats().frames_rejected, 2u);
  EXPECT_EQ(h.loop.reject_counters().total_rejected(), 2u);
  EXPECT_TRUE(std::isfinite(h.loop.last_measurement().qm_rad(0)));
  EXPECT_EQ(h.loop.last_measurement().qm_rad(0), ql_before);
}

TEST(FirmwareLoop, TorqueIsSaturatedAndSlewLimited) {
  Harness h;
  h.opt.torque_limit_Nm << 0.5, 0.5;
  h.opt.torque_slew_Nm_per_s << 100, 100;  // 0.1 N m per tick
  h.opt.max_deflection_rad << 1.0, 1.0;    // derived from 0.5 N m it would be 0.015 rad
  Drives drives(h.opt.bus.drive_node_ids);
  Loop loop(h.opt, h.ctrl, drives, h.bus);
  // Drive the second loop by hand with the same harness feedback.
  for (int i = 0; i < 100 && loop.state() != LoopState::kRun; ++i) {
    h.publish();
    h.bus.clear_sent();
    loop.tick(h.now++);
    h.react_to_sent();
  }
  ASSERT_EQ(loop.state(), LoopState::kRun);
  double prev = loop.last_torque_Nm()(0);
  for (int i = 0; i < 20; ++i) {
    h.publish();
    loop.tick(h.now++);
    const auto& tau = loop.last_torque_Nm();
    EXPECT_LE(tau.cwiseAbs().maxCoeff(), 0.5 + 1e-12);
    EXPECT_LE(std::fabs(tau(0) - prev), 0.1 + 1e-12);
    prev = tau(0);
  }
  EXPECT_GT(loop.stats().torque_saturated_ticks + loop.stats().torque_slew_limited_ticks, 0u);
}

TEST(FirmwareLoop, MissedPeriodsAreCountedAndBeyondTheLimitSafeStop) {
  Harness h;
  h.run_until(LoopState::kRun);
  h.now += 5;  // five periods skipped
  h.step();
  EXPECT_EQ(h.loop.stats().missed_ticks, 5u);
  EXPECT_EQ(h.loop.latched_fault(), Fault::kDeadlineOverrun);
}

// A streamed reference whose host stops sending: while waypoints arrive the loop runs; after the
// last one the reference holds it (smoothly: StreamedReference's contract, its own tests) and,
// once it has held for its hold limit, the loop safe-stops with kReferenceStarved and sends zero
// torque. Not earlier: the look-ahead (60 ms) and the hold limit (10 samples, 100 ms) both pass
// first.
TEST(FirmwareLoop, AStreamThatStopsArrivingIsHeldThenSafeStopsAsStarved) {
  const StreamOptions<double> so;  // 10 ms waypoints, look-ahead 6, starved after 10 held
  StreamedReference<double, 2> ref(so);
  Harness h(options(), streamed_controller(ref));
  ASSERT_TRUE(h.ctrl.config_status().ok());
  const Vec<double, 2> rest(1.1, 1.1);  // where the harness holds the links
  std::uint32_t next = 0;
  // Waypoints up to one sample ahead of run time t, as fj-sim's sender sends them.
  auto send_until = [&](double t_s) {
    while (static_cast<double>(next) * so.sample_period_s <= t_s + so.sample_period_s + 1e-12)
      ASSERT_EQ(ref.push(next++, rest), WaypointResult::kAccepted);
  };
  send_until(0.0);
  h.run_until(LoopState::kRun);
  const Tick run_start = h.loop.run_start_tick();
  for (int i = 0; i < 500; ++i) {
    send_until(h.loop.run_time_s(h.now));
    h.step();
  }
  ASSERT_EQ(h.loop.state(), LoopState::kRun);
  ASSERT_FALSE(ref.starved());
  // The host stops: the last waypoint covers run time (next - 1) * 10 ms.
  const double last_waypoint_s = static_cast<double>(next - 1) * so.sample_period_s;
  Tick stopped_at = 0;
  for (int i = 0; i < 1000 && h.loop.state() == LoopState::kRun; ++i) {
    h.step();
    stopped_at = h.now - 1;
  }
  ASSERT_EQ(h.loop.state(), LoopState::kSafeStop);
  EXPECT_EQ(h.loop.latched_fault(), Fault::kReferenceStarved);
  const double stopped_s = static_cast<double>(stopped_at - run_start) * 1e-3;
  EXPECT_GE(stopped_s, last_waypoint_s + so.hold_limit_samples * so.sample_period_s - 1e-9)
      << "stopped before the hold limit had passed";
  EXPECT_LE(stopped_s, last_waypoint_s + (so.lookahead_samples + so.hold_limit_samples + 2) * so.sample_period_s)
      << "held for longer than the look-ahead and the hold limit";
  ASSERT_EQ(h.count_sent(od::Cmd::kSetInputTorque), 2);
  for (std::size_t i = 0; i < 2; ++i) EXPECT_EQ(*od::decode_set_input_torque(h.bus.sent(i)).get(), 0.0f);
}

// A safe stop in the middle of a stream. The host streams on, on its own clock (a slow ramp
// here). The loop samples the stream in SafeStop, so the ring slides with the host: nothing is
// refused as too early, however long the stop. A resume continues the run clock, so the
// reference picks up the host's current waypoints. Restarting the clock at t = 0 instead would
// replay indices 0.. from a ring overwritten long ago.
TEST(FirmwareLoop, AResumeContinuesAStreamOnTheSendersClock) {
  const StreamOptions<double> so;  // 10 ms waypoints, look-ahead 6
  StreamedReference<double, 2> ref(so);
  Harness h(options(), streamed_controller(ref));
  const double rate_rad_per_sample = 2e-4;  // 0.02 rad/s
  auto waypoint = [&](std::uint32_t k) {
    const double q = 1.1 + rate_rad_per_sample * k;
    return Vec<double, 2>(q, q);
  };
  std::uint32_t next = 0;
  auto send_until = [&](double t_s) {
    while (static_cast<double>(next) * so.sample_period_s <= t_s + so.sample_period_s + 1e-12) {
      ASSERT_EQ(ref.push(next, waypoint(next)), WaypointResult::kAccepted) << next;
      ++next;
    }
  };
  send_until(0.0);
  h.run_until(LoopState::kRun);
  const Tick run_start = h.loop.run_start_tick();
  auto run_s = [&] { return static_cast<double>(h.now - run_start) * 1e-3; };
  for (int i = 0; i < 300; ++i) {
    send_until(run_s());
    h.step();
  }
  ASSERT_EQ(h.loop.state(), LoopState::kRun);
  h.feedback = false;  // the encoders fall silent: SafeStop 200
  for (int i = 0; i < 20; ++i) {
    send_until(run_s());
    h.step();
  }
  ASSERT_EQ(h.loop.state(), LoopState::kSafeStop);
  ASSERT_EQ(h.loop.latched_fault(), Fault::kFeedbackStale);
  // Two seconds stopped: 200 waypoints, six times the ring.
  h.feedback = true;
  for (int i = 0; i < 2000; ++i) {
    send_until(run_s());
    h.step();
  }
  ASSERT_EQ(h.loop.state(), LoopState::kSafeStop);
  // The arm is where the stream is now (the harness moves the links to it), and a resume.
  const double t_resume_s = run_s();
  const double q_now = waypoint(static_cast<std::uint32_t>(t_resume_s / so.sample_period_s))(0);
  h.ql = {q_now, q_now};
  h.qm = {q_now + 0.06, q_now + 0.02};
  send_until(run_s());
  h.step();
  h.loop.request_resume();
  send_until(run_s());
  h.step();
  ASSERT_EQ(h.loop.state(), LoopState::kRun) << describe(h.loop.latched_fault());
  EXPECT_EQ(h.loop.run_start_tick(), run_start);  // the clock went on
  EXPECT_EQ(ref.counters().too_early, 0u);
  EXPECT_FALSE(ref.starved());
  // The reference is the ramp 60 ms late (the look-ahead), at the current run time.
  const double t_s = h.loop.run_time_s(h.now - 1);
  const double expected = 1.1 + rate_rad_per_sample * (t_s - ref.delay_s()) / so.sample_period_s;
  EXPECT_NEAR(ref.sample(t_s).q_rad(0), expected, 1e-9);
  for (int i = 0; i < 200; ++i) {
    send_until(run_s());
    h.step();
  }
  EXPECT_EQ(h.loop.state(), LoopState::kRun);
}

// A host that streams far from where the arm is: the run start is refused (204, zero torque,
// counted), as is a resume while the stream stays there; once the host streams from the arm's
// angles, a resume runs.
TEST(FirmwareLoop, AStreamThatStartsFarFromTheArmIsRefusedUntilItStartsAtTheArm) {
  const StreamOptions<double> so;
  StreamedReference<double, 2> ref(so);
  Harness h(options(), streamed_controller(ref));
  Vec<double, 2> target(1.1, 1.1 + 0.6);  // joint 1: 0.6 rad from the arm (limit 0.5)
  std::uint32_t next = 0;
  auto send_until = [&](double t_s) {
    while (static_cast<double>(next) * so.sample_period_s <= t_s + so.sample_period_s + 1e-12)
      (void)ref.push(next++, target);
  };
  send_until(0.0);
  for (int i = 0; i < 200 && h.loop.state() != LoopState::kSafeStop; ++i) {
    send_until(h.loop.run_time_s(h.now));
    h.step();
  }
  ASSERT_EQ(h.loop.state(), LoopState::kSafeStop);
  EXPECT_EQ(h.loop.latched_fault(), Fault::kReferenceFarFromArm);
  EXPECT_EQ(h.loop.stats().starts_refused, 1u);
  EXPECT_EQ(h.loop.stats().run_ticks, 0u);  // the controller never stepped
  ASSERT_EQ(h.count_sent(od::Cmd::kSetInputTorque), 2);
  for (std::size_t i = 0; i < 2; ++i) EXPECT_EQ(*od::decode_set_input_torque(h.bus.sent(i)).get(), 0.0f);
  h.loop.request_resume();
  send_until(h.loop.run_time_s(h.now));
  h.step();
  EXPECT_EQ(h.loop.state(), LoopState::kSafeStop);
  EXPECT_EQ(h.loop.stats().starts_refused, 2u);
  // The host now streams from the arm; the curve needs its look-ahead and support (10 samples)
  // to be all at the new waypoints.
  target = Vec<double, 2>(1.1, 1.1);
  for (int i = 0; i < 150; ++i) {
    send_until(h.loop.run_time_s(h.now));
    h.step();
  }
  h.loop.request_resume();
  send_until(h.loop.run_time_s(h.now));
  h.step();
  EXPECT_EQ(h.loop.state(), LoopState::kRun) << describe(h.loop.latched_fault());
  EXPECT_EQ(h.loop.stats().starts_refused, 2u);
  EXPECT_GT(h.loop.stats().run_ticks, 0u);
}

// The loop's default start-offset limit, and its validation.
TEST(FirmwareLoop, StartOffsetLimitMustBePositive) {
  LoopOptions<double, 2> o = options();
  EXPECT_TRUE((o.max_start_offset_rad.array() == 0.5).all());
  o.max_start_offset_rad(1) = 0.0;
  EXPECT_STREQ(o.validate().field, "loop.max_start_offset_rad");
  o.max_start_offset_rad(1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(o.validate().ok());
  o.max_start_offset_rad(1) = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(o.validate().ok());
}

// The same stream over the bus, as a host sends it (fj/protocol/waypoint_frame.hpp, one frame
// per joint per waypoint): the loop does not enable its drives before there is a reference;
// on the first waypoint it enables, then runs and tracks what the frames say; a malformed waypoint
// frame is rejected and counted, and an id the drives own cannot be the stream's.
TEST(FirmwareLoop, TakesAStreamedReferenceFromTheBusAndEnablesOnlyOnceItHasOne) {
  const StreamOptions<double> so;
  StreamedReference<double, 2> ref(so);
  WaypointAssembler<double, 2> waypoints(ref);
  DesiredTrajectory<double, 2> traj;
  traj.kind = TrajectoryKind::kStreamed;
  traj.stream = &ref;
  Harness h(options(), Ctrl(Arm::from_physical(TwoLinkPhysicalParams<double>()), traj,
                            TrackingGains<double, 2>(), 1e-3));
  h.loop.take_waypoints(waypoints);
  ASSERT_TRUE(h.loop.config_status().ok());
  const std::uint8_t node = h.opt.bus.waypoint_node_id;
  for (int i = 0; i < 100; ++i) h.step();
  EXPECT_EQ(h.loop.state(), LoopState::kWaitForDrives) << "enabled without a reference";
  EXPECT_EQ(h.count_sent(od::Cmd::kSetAxisState), 0);
  std::uint32_t next = 900;  // the host's own numbering
  auto send_waypoint = [&] {
    for (std::uint8_t j = 0; j < 2; ++j)
      h.bus.push(protocol::waypoint::encode(node, {j, next, static_cast<float>(h.ql[j])}));
    ++next;
  };
  send_waypoint();  // one waypoint is a reference: that position, at rest (StreamedReference)
  h.step();
  EXPECT_EQ(h.loop.state(), LoopState::kEnable);
  send_waypoint();
  h.run_until(LoopState::kRun);
  EXPECT_EQ(waypoints.counters().complete, 2u);
  const auto rejected_before = h.loop.stats().frames_rejected;
  hal::CanFrame bad = protocol::waypoint::encode(node, {0, next, 1.0f});
  bad.dlc = 4;
  h.bus.push(bad);
  for (int i = 0; i < 300; ++i) {
    if (h.loop.run_time_s(h.now) + so.sample_period_s >= static_cast<double>(next - 900) * so.sample_period_s)
      send_waypoint();
    h.step();
    ASSERT_EQ(h.loop.state(), LoopState::kRun) << "tick " << i;
  }
  EXPECT_EQ(h.loop.stats().frames_rejected, rejected_before + 1);
  EXPECT_EQ(h.loop.reject_counters().of(protocol::RejectReason::kWrongDlc), 1u);
  EXPECT_EQ(ref.counters().held, 0u);
  // The reference is the streamed positions (the links at rest where the harness holds them).
  const auto s = ref.sample(h.loop.run_time_s(h.now));
  EXPECT_NEAR(s.q_rad(0), static_cast<float>(h.ql[0]), 1e-6);
  EXPECT_NEAR(s.q_rad(1), static_cast<float>(h.ql[1]), 1e-6);

  // A stream node whose ids a drive owns is refused: node 0x38's waypoint ids 0x710, 0x711 are
  // the heartbeats of CANopen nodes 0x10 and 0x11.
  LoopOptions<double, 2> clash = options();
  clash.bus.waypoint_node_id = 0x38;
  using Cia = protocol::cia402::Cia402DriveBus<2>;
  Cia clash_drives({0x10, 0x11}, {protocol::cia402::DriveScaling{}, protocol::cia402::DriveScaling{}});
  Ctrl c2 = Ctrl(Arm::from_physical(TwoLinkPhysicalParams<double>()), traj, TrackingGains<double, 2>(), 1e-3);
  FirmwareLoop<Ctrl, Cia> clash_loop(clash, c2, clash_drives, h.bus);
  ASSERT_TRUE(clash_loop.config_status().ok());
  clash_loop.take_waypoints(waypoints);
  EXPECT_STREQ(clash_loop.config_status().field, "bus.waypoint_node_id (an id of the drives' protocol)");
}

TEST(FirmwareLoop, ALinkEncoderJumpBeyondTheDeflectionLimitSafeStopsBeforeTheController) {
  LoopOptions<double, 2> o = options();
  o.max_deflection_rad = Vec<double, 2>(0.2, 0.2);  // the harness holds 0.06 and 0.02 rad
  Harness h(o);
  ASSERT_TRUE(h.loop.config_status().ok());
  h.run_until(LoopState::kRun);
  for (int i = 0; i < 20; ++i) h.step();  // in range: no trip
  ASSERT_EQ(h.loop.state(), LoopState::kRun);
  const auto run_ticks = h.loop.stats().run_ticks;
  h.ql[1] += M_PI / 2;  // a quarter-turn glitch of link encoder 1 (SimLinkEncoder's default)
  h.step();
  EXPECT_EQ(h.loop.state(), LoopState::kSafeStop);
  EXPECT_EQ(h.loop.latched_fault(), Fault::kDeflectionOutOfRange);
  // The same tick sends zero torque; the controller never saw the jump as a tracking error.
  ASSERT_EQ(h.count_sent(od::Cmd::kSetInputTorque), 2);
  for (std::size_t i = 0; i < 2; ++i) EXPECT_EQ(*od::decode_set_input_torque(h.bus.sent(i)).get(), 0.0f);
  EXPECT_EQ(h.loop.stats().run_ticks, run_ticks + 1);
  // The glitch over and a resume requested: the run restarts.
  h.ql[1] -= M_PI / 2;
  h.step();
  h.loop.request_resume();
  h.step();
  EXPECT_EQ(h.loop.state(), LoopState::kRun);
  // With the limit off (infinity) the same jump reaches the controller.
  LoopOptions<double, 2> no_limit = options();
  no_limit.max_deflection_rad.setConstant(std::numeric_limits<double>::infinity());
  Harness off(no_limit);
  off.run_until(LoopState::kRun);
  off.ql[1] += M_PI / 2;
  off.step();
  EXPECT_EQ(off.loop.state(), LoopState::kRun);
}

TEST(FirmwareLoop, DeflectionLimitMustBePositive) {
  LoopOptions<double, 2> o = options();
  o.max_deflection_rad(0) = 0.0;  // derived
  EXPECT_TRUE(o.validate().ok());
  o.max_deflection_rad(0) = -0.1;
  EXPECT_STREQ(o.validate().field, "loop.max_deflection_rad");
  o.max_deflection_rad(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(o.validate().ok());
  o.max_deflection_rad(0) = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(o.validate().ok());
}

TEST(FirmwareLoop, InvalidOptionsNeverLeaveBoot) {
  Harness h;
  h.opt.period_s = -1;
  Drives drives(h.opt.bus.drive_node_ids);
  Loop loop(h.opt, h.ctrl, drives, h.bus);
  EXPECT_FALSE(loop.config_status().ok());
  for (int i = 0; i < 10; ++i) {
    h.publish();
    h.bus.clear_sent();
    loop.tick(h.now++);
    EXPECT_EQ(h.bus.sent_count(), 0u);
  }
  EXPECT_EQ(loop.latched_fault(), Fault::kInvalidConfig);
}

// A drive protocol that talks every tick (CiA 402: RPDOs and SYNC) stays silent too when the
// configuration is invalid: here node 0, which is no CANopen node.
TEST(FirmwareLoop, AnInvalidConfigurationSendsNothingWhateverTheProtocol) {
  Harness h;
  using Cia = protocol::cia402::Cia402DriveBus<2>;
  Cia drives({0, 1}, {protocol::cia402::DriveScaling{}, protocol::cia402::DriveScaling{}});
  FirmwareLoop<Ctrl, Cia> loop(h.opt, h.ctrl, drives, h.bus);
  EXPECT_FALSE(loop.config_status().ok());
  for (int i = 0; i < 10; ++i) {
    h.bus.clear_sent();
    loop.tick(h.now++);
    EXPECT_EQ(h.bus.sent_count(), 0u);
  }
  Cia valid({1, 2}, {protocol::cia402::DriveScaling{}, protocol::cia402::DriveScaling{}});
  FirmwareLoop<Ctrl, Cia> talks(h.opt, h.ctrl, valid, h.bus);
  h.bus.clear_sent();
  talks.tick(h.now++);
  EXPECT_EQ(h.bus.sent_count(), 3u);  // RPDO1 per drive, then SYNC, from the first tick
}

// The drives' protocol checks its node ids, and the link encoders' ids must be free of it.
TEST(FirmwareLoop, DriveNodeIdsAreCheckedByTheDriveProtocol) {
  Harness h;
  h.opt.bus.drive_node_ids = {0x00, 0x20};  // 0x20 is beyond CANSimple drives' 0x00..0x1F
  Drives drives(h.opt.bus.drive_node_ids);
  Loop loop(h.opt, h.ctrl, drives, h.bus);
  EXPECT_STREQ(loop.config_status().field, "bus.drive_node_ids");
  h.opt.bus.drive_node_ids = {0x01, 0x01};
  Drives twice(h.opt.bus.drive_node_ids);
  Loop loop2(h.opt, h.ctrl, twice, h.bus);
  EXPECT_FALSE(loop2.config_status().ok());
  EXPECT_TRUE(h.loop.config_status().ok());
}

TEST(FirmwareLoop, TickDoesNotTouchTheHeap) {
  Harness h;
  h.run_until(LoopState::kRun);
  fj::test::NoHeapScope scope;
  for (int i = 0; i < 200; ++i) h.step();
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(h.loop.state(), LoopState::kRun);
}

}  // namespace
}  // namespace fj
