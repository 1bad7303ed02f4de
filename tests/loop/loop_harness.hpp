#pragma once
// The firmware loop's test harness: the paper's arm under the nonadaptive law, two CANSimple
// drives and two link encoders played over a scripted bus (fake_bus.hpp). Header-only, for the
// loop's test files.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "fake_bus.hpp"
#include "fj/control/nonadaptive_controller.hpp"
#include "fj/loop/firmware_loop.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/protocol/odrive_drive_bus.hpp"

namespace fj::test_loop {

namespace od = protocol::odrive;
using Arm = TwoLinkPlanarArm<double>;
using Ctrl = NonadaptiveController<Arm>;
using Drives = od::OdriveDriveBus<2>;
using Loop = FirmwareLoop<Ctrl, Drives>;

inline LoopOptions<double, 2> options() {
  LoopOptions<double, 2> o;
  o.bus = protocol::reference_two_joint_layout();
  for (auto& e : o.bus.link_encoders) {
    e.counts_per_rev = 1u << 20;
    e.max_position_counts = (1 << 20) - 1;
  }
  o.drives[0].gear_ratio = 100;
  o.drives[1].gear_ratio = 100;
  return o;
}

inline bool is_cmd(const hal::CanFrame& f, od::Cmd cmd) { return od::cmd_of(f.id) == static_cast<std::uint8_t>(cmd); }

inline Ctrl make_controller() {
  const TrackingGains<double, 2> gains;
  return Ctrl(Arm::from_physical(TwoLinkPhysicalParams<double>()), paper_trajectory<double>(), gains, 1e-3);
}

// A controller of the harness's arm tracking `ref` (owned by the test, outliving it).
inline Ctrl streamed_controller(StreamedReference<double, 2>& ref) {
  DesiredTrajectory<double, 2> traj;
  traj.kind = TrajectoryKind::kStreamed;
  traj.stream = &ref;
  return Ctrl(Arm::from_physical(TwoLinkPhysicalParams<double>()), traj, TrackingGains<double, 2>(), 1e-3);
}

// Plays the drives and link encoders: answers Set_Axis_State, sends feedback every tick.
struct Harness {
  explicit Harness(const LoopOptions<double, 2>& o = options()) : opt(o) {}
  Harness(const LoopOptions<double, 2>& o, const Ctrl& c) : opt(o), ctrl(c) {}
  test::FakeBus bus;
  LoopOptions<double, 2> opt;
  Ctrl ctrl = make_controller();
  Drives drives{opt.bus.drive_node_ids};
  Loop loop{opt, ctrl, drives, bus};
  std::array<od::AxisState, 2> axis_state{od::AxisState::kIdle, od::AxisState::kIdle};
  std::array<std::uint32_t, 2> axis_error{0, 0};
  std::uint8_t seq = 0;
  bool feedback = true;
  bool heartbeats = true;
  Tick now = 0;
  std::array<double, 2> ql{1.1, 1.1}, qm{1.16, 1.12};
  std::array<double, 2> dql{0, 0};        // link velocity on the wire [rad/s]
  std::array<bool, 2> link_silent{false, false};  // this joint's link frame is lost
  std::int32_t link_count_offset = 0;     // added to joint 0's link readings (wrap tests)

  void publish() {
    for (std::size_t j = 0; j < 2; ++j) {
      const std::uint8_t node = opt.bus.drive_node_ids[j];
      if (heartbeats && now % 10 == 0) {
        od::Heartbeat hb;
        hb.axis_error = axis_error[j];
        hb.axis_state = axis_state[j];
        bus.push(od::encode_heartbeat(node, hb));
      }
      if (!feedback) continue;
      const od::EncoderEstimates est{opt.drives[j].motor_position_rev(qm[j]), 0.0f};
      bus.push(*od::encode_encoder_estimates(node, est));
      if (link_silent[j]) continue;
      protocol::link::LinkEncoderState s;
      const std::int64_t counts = std::llround(ql[j] / (2 * M_PI) * (1 << 20)) + (j == 0 ? link_count_offset : 0);
      s.position_counts = static_cast<std::int32_t>(((counts % (1 << 20)) + (1 << 20)) % (1 << 20));
      s.velocity_raw = static_cast<std::int16_t>(std::lround(dql[j] * 1000));
      s.sequence = seq;
      bus.push(protocol::link::encode_link_encoder_state(opt.bus.link_encoders[j].node_id, s));
    }
    ++seq;
  }
  void react_to_sent() {
    for (std::size_t i = 0; i < bus.sent_count(); ++i) {
      const auto& f = bus.sent(i);
      const std::size_t j = od::node_of(f.id) == opt.bus.drive_node_ids[0] ? 0 : 1;
      if (is_cmd(f, od::Cmd::kSetAxisState)) axis_state[j] = od::AxisState::kClosedLoopControl;
      if (is_cmd(f, od::Cmd::kEstop)) axis_state[j] = od::AxisState::kIdle;
      if (is_cmd(f, od::Cmd::kClearErrors)) axis_error[j] = 0;
    }
  }
  void step() {
    publish();
    bus.clear_sent();
    loop.tick(now++);
    react_to_sent();
  }
  int count_sent(od::Cmd cmd) const {
    int n = 0;
    for (std::size_t i = 0; i < bus.sent_count(); ++i) n += is_cmd(bus.sent(i), cmd);
    return n;
  }
  void run_until(LoopState s, int max_ticks = 200) {
    for (int i = 0; i < max_ticks && loop.state() != s; ++i) step();
    ASSERT_EQ(loop.state(), s);
  }
};

}  // namespace fj::test_loop
