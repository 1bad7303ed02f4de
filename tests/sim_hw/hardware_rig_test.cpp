// HardwareRig: the plant driven through CAN by simulated drives and observed by simulated
// encoders, against the plant integrated directly; timing on a serialised bus; the watchdog in
// the loop; the measured bus load; determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include "fj/model/one_link_arm.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "frame_decoder.hpp"
#include "fj/protocol/link_encoder_frame.hpp"
#include "fj/protocol/odrive_cansimple.hpp"
#include "fj/sim/hardware_rig.hpp"
#include "sim_hw_helpers.hpp"

namespace fj::sim {
namespace {

namespace odrive = protocol::odrive;
namespace link = protocol::link;
using fj::test::drain;
using fj::test::ideal_bus;
using Arm2 = TwoLinkPlanarArm<double>;
using Arm1 = OneLinkArm<double>;

Plant<Arm2> two_link_plant() {
  return Plant<Arm2>(Arm2::from_physical(TwoLinkPhysicalParams<double>{}),
                     PlantOptions<double, 2>{});
}
Plant<Arm1> one_link_plant() {
  return Plant<Arm1>(Arm1::from_physical(OneLinkPhysicalParams<double>{}),
                     PlantOptions<double, 1>{});
}

// Links at rest at q_l, motors at the static equilibrium that holds them.
template <class Model>
PlantState<double, Model::kDof> at_rest(const Plant<Model>& p, const Vec<double, Model::kDof>& q) {
  PlantState<double, Model::kDof> x;
  x.ql_rad = q;
  x.qm_rad = p.static_motor_position(q);
  return x;
}

HardwareRigOptions<1> one_joint_rig_options() {
  HardwareRigOptions<1> o;
  o.layout.drive_node_ids = {0x00};
  o.layout.link_encoders[0] = single_turn_link_encoder(0x20);
  return o;
}

// What the firmware does on its endpoint, reduced to sending.
template <std::size_t N>
void send_all(SimCanEndpoint& host, const HardwareRigOptions<N>& o, odrive::AxisState s) {
  for (std::size_t j = 0; j < N; ++j)
    ASSERT_EQ(host.send(odrive::encode_set_axis_state(o.layout.drive_node_ids[j], s)),
              hal::IoResult::kOk);
}
template <std::size_t N, int M>
void send_torques(SimCanEndpoint& host, const HardwareRigOptions<N>& o,
                  const Vec<double, M>& joint_Nm) {
  for (std::size_t j = 0; j < N; ++j) {
    const float motor_Nm = o.drives[j].conversion.motor_torque_Nm(joint_Nm(static_cast<int>(j)));
    ASSERT_EQ(host.send(*odrive::encode_set_input_torque(o.layout.drive_node_ids[j], motor_Nm)),
              hal::IoResult::kOk);
  }
}

TEST(HardwareRig, ConstantTorqueOverCanMatchesThePlantIntegratedDirectly) {
  const Plant<Arm2> plant = two_link_plant();
  const auto x0 = at_rest(plant, Vec<double, 2>(1.1, 1.1));
  HardwareRigOptions<2> opt = reference_two_joint_rig_options();
  opt.drives[0].conversion.gear_ratio = 9.0;
  opt.drives[1].conversion.gear_ratio = -6.0;  // reversed mounting
  SimCanBus bus(ideal_bus());
  SimCanEndpoint& host = bus.attach("firmware");
  HardwareRig<Arm2> rig(bus, plant, x0, opt);

  // Gravity hold plus a step, so the arm moves through a large part of its range.
  const Vec<double, 2> tau_Nm = plant.model().gravity(x0.ql_rad) + Vec<double, 2>(0.3, -0.2);
  send_all(host, opt, odrive::AxisState::kClosedLoopControl);
  constexpr int kTicks = 500;  // 0.5 s at 1 kHz
  for (int k = 0; k < kTicks; ++k) {
    send_torques(host, opt, tau_Nm);
    rig.advance(1'000);
    drain(host);
  }
  ASSERT_EQ(rig.now_us(), 500'000u);

  // (1) The plant integrated directly with the torque as it crossed the wire (float, motor
  // side) and came back through the gear: the same arithmetic, so the same doubles.
  Vec<double, 2> tau_wire_Nm;
  for (int j = 0; j < 2; ++j) {
    const auto& conv = opt.drives[static_cast<std::size_t>(j)].conversion;
    tau_wire_Nm(j) = static_cast<double>(conv.motor_torque_Nm(tau_Nm(j))) * conv.gear_ratio;
  }
  EXPECT_EQ(rig.applied_torque_Nm(), tau_wire_Nm);
  auto x_wire = x0;
  auto x_exact = x0;
  for (int k = 0; k < kTicks * 10; ++k) {
    x_wire = plant.step(x_wire, tau_wire_Nm, 0.001 / 10);
    x_exact = plant.step(x_exact, tau_Nm, 0.001 / 10);
  }
  EXPECT_EQ(rig.state().ql_rad, x_wire.ql_rad);
  EXPECT_EQ(rig.state().qm_rad, x_wire.qm_rad);
  EXPECT_EQ(rig.state().dql_rad_s, x_wire.dql_rad_s);
  EXPECT_EQ(rig.state().dqm_rad_s, x_wire.dqm_rad_s);

  // (2) Against the unrounded torque: the wire carries tau_j / N_j as a float, so the applied
  // joint torque differs from tau_j by at most w_j = half an ulp of that float times |N_j|.
  // At that scale (1e-8 Nm) the plant's response is linear in the torque error, and the norm
  // of a linear function over the box |d_j| <= w_j is largest at a corner: the tolerance is the
  // largest deviation of the four direct runs with tau +- w (plus 1 % for second-order terms).
  // It comes out near 1e-7 rad after 0.5 s: the arm falls away from its start, which
  // amplifies a constant torque error more than a free rotor (d tau T^2 / 2 J) would.
  Vec<double, 2> w_Nm;
  for (int j = 0; j < 2; ++j) {
    const auto& conv = opt.drives[static_cast<std::size_t>(j)].conversion;
    const float wire = conv.motor_torque_Nm(tau_Nm(j));
    const float up = std::nextafter(wire, std::numeric_limits<float>::infinity()) - wire;
    const float down = wire - std::nextafter(wire, -std::numeric_limits<float>::infinity());
    w_Nm(j) = 0.5 * static_cast<double>(std::max(up, down)) * std::abs(conv.gear_ratio);
  }
  ASSERT_LE((tau_wire_Nm - tau_Nm).cwiseAbs().maxCoeff(), w_Nm.maxCoeff());
  auto run_direct = [&](const Vec<double, 2>& tau) {
    auto x = x0;
    for (int k = 0; k < kTicks * 10; ++k) x = plant.step(x, tau, 0.001 / 10);
    return x;
  };
  double tolerance_rad = 0.0;
  for (const double s0 : {-1.0, 1.0})
    for (const double s1 : {-1.0, 1.0}) {
      const auto x = run_direct(tau_Nm + Vec<double, 2>(s0 * w_Nm(0), s1 * w_Nm(1)));
      tolerance_rad = std::max({tolerance_rad, (x.qm_rad - x_exact.qm_rad).cwiseAbs().maxCoeff(),
                                (x.ql_rad - x_exact.ql_rad).cwiseAbs().maxCoeff()});
    }
  tolerance_rad *= 1.01;
  const double dev_qm = (rig.state().qm_rad - x_exact.qm_rad).cwiseAbs().maxCoeff();
  const double dev_ql = (rig.state().ql_rad - x_exact.ql_rad).cwiseAbs().maxCoeff();
  EXPECT_LE(dev_qm, tolerance_rad);
  EXPECT_LE(dev_ql, tolerance_rad);
  EXPECT_GT(dev_qm, 0.0);  // the rounding is real
  EXPECT_LT(tolerance_rad, 1e-6);
  std::printf("deviation from the unrounded torque %.3g rad, tolerance %.3g rad\n",
              std::max(dev_qm, dev_ql), tolerance_rad);
  // The arm really moved: this is not a comparison of two resting states.
  EXPECT_GT((rig.state().ql_rad - x0.ql_rad).cwiseAbs().maxCoeff(), 0.05);
}

TEST(HardwareRig, FeedbackFramesDescribeTheStateAtTheirSampleTime) {
  const Plant<Arm2> plant = two_link_plant();
  HardwareRigOptions<2> opt = reference_two_joint_rig_options();
  opt.drives[1].conversion.gear_ratio = -6.0;
  opt.drives[1].conversion.joint_offset_rad = 0.2;
  SimCanBus bus(ideal_bus());
  SimCanEndpoint& host = bus.attach("firmware");
  HardwareRig<Arm2> rig(bus, plant, at_rest(plant, Vec<double, 2>(0.4, -0.3)), opt);
  for (int k = 0; k < 250; ++k) {  // unpowered: the arm falls under gravity
    drain(host);
    rig.advance(1'000);
  }
  // On the ideal wire, the frames read now were sampled now.
  protocol::FrameDecoder<2> decoder(opt.layout);
  int estimates = 0, links = 0;
  for (const auto& f : drain(host)) {
    const auto d = decoder.decode(f);
    ASSERT_TRUE(d.accepted());
    EXPECT_EQ(d.timestamp_ticks, rig.now_us());
    if (const auto* e = std::get_if<protocol::EncoderEstimatesMsg>(&d.content)) {
      const auto& conv = opt.drives[e->joint].conversion;
      const int j = static_cast<int>(e->joint);
      EXPECT_EQ(e->estimates.position_rev, conv.motor_position_rev(rig.state().qm_rad(j)));
      EXPECT_EQ(e->estimates.velocity_rev_s, conv.motor_velocity_rev_s(rig.state().dqm_rad_s(j)));
      ++estimates;
    }
    if (const auto* l = std::get_if<protocol::LinkEncoderMsg>(&d.content)) {
      const int j = static_cast<int>(l->joint);
      EXPECT_EQ(l->state.position_counts,
                rig.encoder(l->joint).ideal_counts(rig.state().ql_rad(j)));
      EXPECT_EQ(l->state.velocity_raw,
                link::quantize_velocity(static_cast<float>(rig.state().dql_rad_s(j))));
      ++links;
    }
  }
  EXPECT_EQ(estimates, 2);
  EXPECT_EQ(links, 2);
  EXPECT_GT(std::abs(rig.state().dql_rad_s(0)), 0.1);  // it is moving
}

TEST(HardwareRig, DriveWatchdogDisarmsTheMotorWhenTheFirmwareStopsCommanding) {
  const Plant<Arm1> plant = one_link_plant();
  HardwareRigOptions<1> opt = one_joint_rig_options();
  opt.drives[0].watchdog_timeout_us = 20'000;
  SimCanBus bus(ideal_bus());
  SimCanEndpoint& host = bus.attach("firmware");
  const auto x0 = at_rest(plant, Vec<double, 1>(0.7));
  HardwareRig<Arm1> rig(bus, plant, x0, opt);
  const Vec<double, 1> hold_Nm = plant.model().gravity(x0.ql_rad);
  send_all(host, opt, odrive::AxisState::kClosedLoopControl);
  for (int k = 0; k < 100; ++k) {  // last command at t = 99 ms
    send_torques(host, opt, hold_Nm);
    rig.advance(1'000);
    drain(host);
  }
  EXPECT_NEAR(rig.state().ql_rad(0), 0.7, 1e-6);  // held (to the float rounding of the hold)
  while (rig.now_us() < 119'000) rig.advance(1'000);
  EXPECT_TRUE(rig.drive(0).armed());  // 19.9 ms after the last command at the last check
  EXPECT_NE(rig.applied_torque_Nm()(0), 0.0);
  rig.advance(1'000);  // checks at 119.0 ms: 20 ms without a command
  EXPECT_FALSE(rig.drive(0).armed());
  EXPECT_EQ(rig.applied_torque_Nm()(0), 0.0);
  EXPECT_EQ(rig.drive(0).axis_error(), kAxisErrorWatchdogExpired);
  for (int k = 0; k < 200; ++k) rig.advance(1'000);
  EXPECT_LT(rig.state().ql_rad(0), 0.6);  // unpowered, the link falls
}

TEST(HardwareRig, SerialisedBusAppliesACommandAtTheFirstSubstepAfterItsArbitratedArrival) {
  const Plant<Arm1> plant = one_link_plant();
  HardwareRigOptions<1> opt = one_joint_rig_options();
  opt.plant_substeps = 1;
  SimCanBusOptions bus_opt = ideal_bus();
  bus_opt.bitrate_bps = 1e6;
  SimCanBus bus(bus_opt);
  SimCanEndpoint& host = bus.attach("firmware");
  HardwareRig<Arm1> rig(bus, plant, at_rest(plant, Vec<double, 1>(0.7)), opt);
  send_all(host, opt, odrive::AxisState::kClosedLoopControl);
  while (rig.now_us() < 10'000) rig.advance(100);
  ASSERT_TRUE(rig.drive(0).armed());
  drain(host);
  // At 10 ms the drive's estimate (0x009) and the link frame (0x401) are published; the torque
  // (0x00E) sent now arbitrates between them: 0x009 ends at +135 us, 0x00E at +230 us.
  ASSERT_EQ(host.send(*odrive::encode_set_input_torque(0x00, 0.125f)), hal::IoResult::kOk);
  std::vector<double> applied;
  for (int k = 0; k < 4; ++k) {
    rig.advance(100);
    applied.push_back(rig.drive(0).applied_motor_torque_Nm());
  }
  EXPECT_EQ(applied, (std::vector<double>{0.0, 0.0, 0.0, 0.125}));  // acts from t = 10.3 ms
  const auto frames = drain(host);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].id, odrive::can_id(0x00, odrive::Cmd::kGetEncoderEstimates));
  EXPECT_EQ(frames[0].timestamp_ticks, 10'135u);
  EXPECT_EQ(frames[1].id, link::state_can_id(0x20));
  EXPECT_EQ(frames[1].timestamp_ticks, 10'365u);
}

TEST(HardwareRig, MeasuredBusLoadOfTwoJointsAt1kHzIsTheProtocolDocumentsWorstCase) {
  // docs/can/protocol.md: 732 700 bit/s with worst-case stuffing (2 estimates, 2 torques,
  // 2 link frames per ms, 2 heartbeats per 100 ms). The simulated wire serialises every frame
  // at that length, so one second of traffic occupies it for exactly 732 700 us.
  const Plant<Arm2> plant = two_link_plant();
  const HardwareRigOptions<2> opt = reference_two_joint_rig_options();
  SimCanBusOptions bus_opt = ideal_bus();
  bus_opt.bitrate_bps = 1e6;
  SimCanBus bus(bus_opt);
  SimCanEndpoint& host = bus.attach("firmware");
  HardwareRig<Arm2> rig(bus, plant, at_rest(plant, Vec<double, 2>(1.1, 1.1)), opt);
  std::uint64_t worst_estimate_age_us = 0;
  for (int k = 0; k < 1'000; ++k) {
    send_torques(host, opt, Vec<double, 2>::Zero().eval());
    rig.advance(1'000);
    for (const auto& f : drain(host)) {
      if (odrive::cmd_of(f.id) != static_cast<std::uint8_t>(odrive::Cmd::kGetEncoderEstimates) ||
          f.id > 0x3FF)
        continue;
      const std::uint64_t age = f.timestamp_ticks - static_cast<std::uint64_t>(k) * 1'000;
      worst_estimate_age_us = age > worst_estimate_age_us ? age : worst_estimate_age_us;
    }
  }
  EXPECT_EQ(bus.wire_busy_us(), 732'700u);
  EXPECT_EQ(bus.totals().tx_busy, 0u);
  EXPECT_EQ(bus.totals().rx_overruns, 0u);
  // Estimates published at tick k reach the firmware within the same period.
  EXPECT_LT(worst_estimate_age_us, 1'000u);
}

// A crude feedback law through the bus, so that losses and noise change the trajectory.
PlantState<double, 2> lossy_noisy_run(std::uint64_t bus_seed) {
  const Plant<Arm2> plant = two_link_plant();
  HardwareRigOptions<2> opt = reference_two_joint_rig_options();
  for (auto& e : opt.link_encoders) e.noise_counts = 2.0;
  SimCanBusOptions bus_opt;
  bus_opt.seed = bus_seed;
  bus_opt.drop_probability = 0.1;
  bus_opt.latency_us = 50;
  bus_opt.latency_jitter_us = 30;
  SimCanBus bus(bus_opt);
  SimCanEndpoint& host = bus.attach("firmware");
  const auto x0 = at_rest(plant, Vec<double, 2>(1.1, 1.1));
  HardwareRig<Arm2> rig(bus, plant, x0, opt);
  protocol::FrameDecoder<2> decoder(opt.layout);
  Vec<double, 2> ql_rad = x0.ql_rad;
  send_all(host, opt, odrive::AxisState::kClosedLoopControl);
  for (int k = 0; k < 300; ++k) {
    hal::CanFrame f;
    while (host.receive(f) == hal::IoResult::kOk) {
      const auto d = decoder.decode(f);
      if (const auto* l = std::get_if<protocol::LinkEncoderMsg>(&d.content))
        ql_rad(static_cast<int>(l->joint)) =
            opt.layout.link_encoders[l->joint].position_rad<double>(l->state.position_counts);
    }
    const Vec<double, 2> tau =
        plant.model().gravity(ql_rad) + 5.0 * (Vec<double, 2>(1.2, 1.0) - ql_rad);
    send_torques(host, opt, tau);
    rig.advance(1'000);
  }
  EXPECT_GT(bus.totals().frames_dropped, 0u);
  return rig.state();
}

TEST(HardwareRig, SameSeedsGiveTheSameRunBitForBitAndAnotherSeedDiffers) {
  const auto a = lossy_noisy_run(5);
  const auto b = lossy_noisy_run(5);
  const auto c = lossy_noisy_run(6);
  EXPECT_EQ(a.ql_rad, b.ql_rad);
  EXPECT_EQ(a.dqm_rad_s, b.dqm_rad_s);
  EXPECT_NE(a.ql_rad, c.ql_rad);
}

TEST(HardwareRig, InvalidOptionsLeaveAnInertRig) {
  HardwareRigOptions<2> opt = reference_two_joint_rig_options();
  opt.plant_substeps = 0;
  SimCanBus bus(ideal_bus());
  SimCanEndpoint& host = bus.attach("host");
  const Plant<Arm2> plant = two_link_plant();
  const auto x0 = at_rest(plant, Vec<double, 2>(0.3, 0.2));
  HardwareRig<Arm2> no_substeps(bus, plant, x0, opt);
  EXPECT_FALSE(no_substeps.config_status().ok());
  EXPECT_STREQ(no_substeps.config_status().field, "rig.plant_substeps");
  opt = reference_two_joint_rig_options();
  opt.layout.drive_node_ids = {4, 4};
  HardwareRig<Arm2> duplicate_nodes(bus, plant, x0, opt);
  EXPECT_FALSE(duplicate_nodes.config_status().ok());
  // Inert: nothing attached or sent, the plant does not move, no torque.
  duplicate_nodes.advance(1000);
  EXPECT_EQ(duplicate_nodes.state().ql_rad, x0.ql_rad);
  EXPECT_EQ(duplicate_nodes.applied_torque_Nm().cwiseAbs().maxCoeff(), 0.0);
  bus.advance_to(2000);
  hal::CanFrame f;
  EXPECT_EQ(host.receive(f), hal::IoResult::kBusy);
}

}  // namespace
}  // namespace fj::sim
