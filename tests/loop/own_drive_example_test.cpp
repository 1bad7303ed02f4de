// docs/own_drive.md's example: a third hal::DriveBus, for a made-up protocol, written as that
// page says, and the loop running on it. The protocol (node n = 1..31, classic CAN):
//   feedback 0x100 + n, 8 bytes: position [rev], velocity [rev/s], float32 little-endian
//   status   0x140 + n, 2 bytes: state (0 disabled, 1 enabled, 2 fault, other: unknown), error
//   command  0x180 + n, 5 bytes: torque [N m] float32, flags (bit 0 clear faults, 1 disable,
//            2 enable, 3 the torque is this tick's command); one per drive per tick, if any.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "fake_bus.hpp"
#include "fj/control/nonadaptive_controller.hpp"
#include "fj/hal/drive.hpp"
#include "fj/loop/firmware_loop.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/protocol/link_encoder_frame.hpp"

namespace fj::own_drive_example {

inline constexpr std::uint32_t kFeedbackBase = 0x100, kStatusBase = 0x140, kCommandBase = 0x180;
inline constexpr std::uint8_t kClear = 1, kDisable = 2, kEnable = 4, kTorque = 8;

inline void put_f32(hal::CanFrame& f, std::size_t at, float v) {
  const auto u = std::bit_cast<std::uint32_t>(v);
  for (std::size_t b = 0; b < 4; ++b) f.data[at + b] = static_cast<std::uint8_t>(u >> (8 * b));
}
inline float get_f32(const hal::CanFrame& f, std::size_t at) {
  std::uint32_t u = 0;
  for (std::size_t b = 0; b < 4; ++b) u |= static_cast<std::uint32_t>(f.data[at + b]) << (8 * b);
  return std::bit_cast<float>(u);
}

template <std::size_t N>
class ExampleDriveBus {
 public:
  static constexpr std::size_t kDrives = N;
  static constexpr std::size_t kMaxFramesPerTick = N;  // one command frame per drive

  constexpr explicit ExampleDriveBus(const std::array<std::uint8_t, N>& node_ids) : node_ids_(node_ids) {}

  constexpr ConfigStatus config_status() const {
    for (std::size_t j = 0; j < N; ++j) {
      if (node_ids_[j] < 1 || node_ids_[j] > 31) return {ConfigError::kOutOfRange, "bus.drive_node_ids"};
      for (std::size_t k = 0; k < j; ++k)
        if (node_ids_[k] == node_ids_[j]) return {ConfigError::kOutOfRange, "bus.drive_node_ids (duplicate)"};
    }
    return {};
  }
  constexpr bool uses_id(std::uint32_t id) const { return joint_of_id(id) < N; }
  constexpr std::size_t joint_of_id(std::uint32_t id) const {
    if (id < kFeedbackBase || id >= kCommandBase + 0x40) return N;
    return hal::joint_of_node(node_ids_, static_cast<std::uint8_t>(id & 0x3F));
  }

  constexpr hal::DriveRx receive(const hal::CanFrame& f, Tick now) {
    const std::size_t j = joint_of_id(f.id);
    if (j >= N) return {};
    if (f.is_fd()) return hal::drive_rx_rejected(j, protocol::RejectReason::kFdFormat);
    const std::uint32_t base = f.id & ~0x3Fu;
    if (base == kFeedbackBase) {
      if (f.dlc != 8) return hal::drive_rx_rejected(j, protocol::RejectReason::kWrongDlc);
      const float p = get_f32(f, 0), v = get_f32(f, 4);
      if (!std::isfinite(p) || !std::isfinite(v)) return hal::drive_rx_rejected(j, protocol::RejectReason::kNonFinite);
      feedback_[j] = Sample<hal::DriveFeedback>::at({p, v, 0.0f, false}, now);
      return {hal::DriveRxKind::kFeedback, j, {}};
    }
    if (base == kStatusBase) {
      if (f.dlc != 2) return hal::drive_rx_rejected(j, protocol::RejectReason::kWrongDlc);
      hal::DriveStatus s;
      s.state = f.data[0] == 0   ? hal::DriveState::kDisabled
                : f.data[0] == 1 ? hal::DriveState::kEnabled
                : f.data[0] == 2 ? hal::DriveState::kFault
                                 : hal::DriveState::kUnknown;  // never guessed enabled
      s.error_code = f.data[1];
      s.error = f.data[1] != 0;
      status_[j] = Sample<hal::DriveStatus>::at(s, now);
      return {hal::DriveRxKind::kStatus, j, {}};
    }
    // A command on the bus (another host's): valid or not, nothing the loop reads.
    return f.dlc == 5 ? hal::DriveRx{hal::DriveRxKind::kOther, j, {}}
                      : hal::drive_rx_rejected(j, protocol::RejectReason::kWrongDlc);
  }

  constexpr std::uint32_t transmit(const hal::DriveCommand<N>& cmd, Tick /*now*/,
                                   hal::FrameBatch<kMaxFramesPerTick>& out) const {
    std::uint32_t refused = 0;
    for (std::size_t j = 0; j < N; ++j) {
      auto flags = static_cast<std::uint8_t>((cmd.clear_faults ? kClear : 0) |
                                             (cmd.disable ? kDisable : 0) | (cmd.enable ? kEnable : 0));
      float torque_Nm = 0.0f;
      if (cmd.send_torque) {
        if (std::isfinite(cmd.motor_torque_Nm[j])) {
          flags = static_cast<std::uint8_t>(flags | kTorque);
          torque_Nm = cmd.motor_torque_Nm[j];
        } else {
          ++refused;  // never on the wire
        }
      }
      if (flags == 0) continue;
      hal::CanFrame f;
      f.id = kCommandBase + node_ids_[j];
      f.dlc = 5;
      put_f32(f, 0, torque_Nm);
      f.data[4] = flags;
      out.push(f);
    }
    return refused;
  }

  constexpr void forget_status() { status_ = {}; }
  constexpr const Sample<hal::DriveFeedback>& feedback(std::size_t j) const { return feedback_[j]; }
  constexpr const Sample<hal::DriveStatus>& status(std::size_t j) const { return status_[j]; }

 private:
  std::array<std::uint8_t, N> node_ids_{};
  std::array<Sample<hal::DriveFeedback>, N> feedback_{};
  std::array<Sample<hal::DriveStatus>, N> status_{};
};

static_assert(hal::DriveBus<ExampleDriveBus<2>>);

namespace {

using ExampleBus = ExampleDriveBus<2>;

hal::CanFrame example_frame(std::uint32_t id, std::uint8_t dlc) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = dlc;
  return f;
}

TEST(ExampleDriveBus, ChecksItsNodeIdsAndOwnsExactlyItsIds) {
  EXPECT_TRUE(ExampleBus({1, 2}).config_status().ok());
  EXPECT_STREQ(ExampleBus({0, 2}).config_status().field, "bus.drive_node_ids");
  EXPECT_STREQ(ExampleBus({2, 2}).config_status().field, "bus.drive_node_ids (duplicate)");
  const ExampleBus bus({1, 2});
  EXPECT_TRUE(bus.uses_id(0x101));
  EXPECT_TRUE(bus.uses_id(0x182));
  EXPECT_FALSE(bus.uses_id(0x103));  // node 3 is not configured
  EXPECT_FALSE(bus.uses_id(0x400));  // link encoder 0x20's frame
  EXPECT_EQ(bus.joint_of_id(0x142), 1u);
  EXPECT_EQ(bus.joint_of_id(0x7FF), 2u);
}

TEST(ExampleDriveBus, OneCommandFramePerDriveCarriesEveryRequestAndOnlyAFiniteTorque) {
  const ExampleBus bus({1, 2});
  hal::FrameBatch<ExampleBus::kMaxFramesPerTick> out;
  EXPECT_EQ(bus.transmit({}, 0, out), 0u);
  EXPECT_EQ(out.count, 0u);  // nothing asked, nothing sent

  hal::DriveCommand<2> cmd;
  cmd.clear_faults = true;
  cmd.enable = true;
  cmd.send_torque = true;
  cmd.motor_torque_Nm = {0.25f, std::numeric_limits<float>::quiet_NaN()};
  EXPECT_EQ(bus.transmit(cmd, 0, out), 1u);  // the NaN is refused and counted
  ASSERT_EQ(out.count, 2u);
  EXPECT_EQ(out.frames[0].id, 0x181u);
  EXPECT_EQ(out.frames[0].data[4], kClear | kEnable | kTorque);
  EXPECT_EQ(get_f32(out.frames[0], 0), 0.25f);
  EXPECT_EQ(out.frames[1].id, 0x182u);
  EXPECT_EQ(out.frames[1].data[4], kClear | kEnable);  // the requests still go, the torque not
}

TEST(ExampleDriveBus, FramesOfItsIdsAreValidatedAndNothingIsStoredFromARejectedOne) {
  ExampleBus bus({1, 2});
  hal::CanFrame fb = example_frame(0x101, 8);
  put_f32(fb, 0, 1.5f);
  put_f32(fb, 4, -0.5f);
  EXPECT_EQ(bus.receive(fb, 7).kind, hal::DriveRxKind::kFeedback);
  EXPECT_EQ(bus.feedback(0).value.position_rev, 1.5f);
  EXPECT_EQ(bus.feedback(0).tick, 7u);

  hal::CanFrame nan = fb;
  put_f32(nan, 4, std::numeric_limits<float>::infinity());
  const hal::DriveRx r = bus.receive(nan, 8);
  EXPECT_EQ(r.kind, hal::DriveRxKind::kRejected);
  EXPECT_EQ(r.reason, protocol::RejectReason::kNonFinite);
  EXPECT_EQ(bus.feedback(0).tick, 7u);
  EXPECT_EQ(bus.receive(example_frame(0x101, 6), 8).reason, protocol::RejectReason::kWrongDlc);
  EXPECT_EQ(bus.receive(example_frame(0x103, 8), 8).kind, hal::DriveRxKind::kNotMine);

  hal::CanFrame st = example_frame(0x142, 2);
  st.data[0] = 9;  // a state the protocol does not map
  EXPECT_EQ(bus.receive(st, 9).kind, hal::DriveRxKind::kStatus);
  EXPECT_EQ(bus.status(1).value.state, hal::DriveState::kUnknown);
  bus.forget_status();
  EXPECT_FALSE(bus.status(1).valid);
}

// The loop on the example bus: two drives played by the test (they obey the command flags and
// report their state every 10 ticks) and two link encoders, as tests/loop/loop_harness.hpp does
// for CANSimple.
struct ExampleRig {
  using Arm = TwoLinkPlanarArm<double>;
  using Ctrl = NonadaptiveController<Arm>;
  using Loop = FirmwareLoop<Ctrl, ExampleBus, test::FakeBus>;

  static LoopOptions<double, 2> rig_options() {
    LoopOptions<double, 2> o;
    o.bus = protocol::reference_two_joint_layout();
    o.bus.drive_node_ids = {1, 2};
    for (auto& e : o.bus.link_encoders) {
      e.counts_per_rev = 1u << 20;
      e.max_position_counts = (1 << 20) - 1;
    }
    o.drives[0].gear_ratio = 100;
    o.drives[1].gear_ratio = 100;
    return o;
  }

  LoopOptions<double, 2> opt = rig_options();
  test::FakeBus can;
  Ctrl ctrl{Arm::from_physical(TwoLinkPhysicalParams<double>()), paper_trajectory<double>(),
            TrackingGains<double, 2>(), 1e-3};
  ExampleBus drives{opt.bus.drive_node_ids};
  Loop loop{opt, ctrl, drives, can};
  std::array<std::uint8_t, 2> state{0, 0}, error{0, 0};
  std::array<double, 2> ql{1.1, 1.1}, qm{1.16, 1.12};
  std::uint8_t seq = 0;
  Tick now = 0;

  void step() {
    for (std::size_t j = 0; j < 2; ++j) {
      const std::uint8_t node = opt.bus.drive_node_ids[j];
      if (now % 10 == 0) {
        hal::CanFrame s = example_frame(kStatusBase + node, 2);
        s.data[0] = state[j];
        s.data[1] = error[j];
        can.push(s);
      }
      hal::CanFrame fb = example_frame(kFeedbackBase + node, 8);
      put_f32(fb, 0, opt.drives[j].motor_position_rev(qm[j]));
      put_f32(fb, 4, 0.0f);
      can.push(fb);
      protocol::link::LinkEncoderState l;
      l.position_counts = static_cast<std::int32_t>(std::llround(ql[j] / (2 * M_PI) * (1 << 20)));
      l.sequence = seq;
      can.push(protocol::link::encode_link_encoder_state(opt.bus.link_encoders[j].node_id, l));
    }
    ++seq;
    can.clear_sent();
    loop.tick(now++);
    for (std::size_t i = 0; i < can.sent_count(); ++i) {
      const hal::CanFrame& f = can.sent(i);
      const std::size_t j = f.id == kCommandBase + opt.bus.drive_node_ids[0] ? 0 : 1;
      if (f.data[4] & kClear) {
        error[j] = 0;
        if (state[j] == 2) state[j] = 0;
      }
      if (f.data[4] & kDisable) state[j] = 0;
      if ((f.data[4] & kEnable) && error[j] == 0) state[j] = 1;
    }
  }
  bool run_until(LoopState s, int max_ticks = 300) {
    for (int i = 0; i < max_ticks && loop.state() != s; ++i) step();
    return loop.state() == s;
  }
};

TEST(ExampleDriveBus, TheLoopRunsOnItFaultsOnADriveErrorAndRecovers) {
  ExampleRig rig;
  ASSERT_TRUE(rig.loop.config_status().ok()) << rig.loop.config_status().field;
  ASSERT_TRUE(rig.run_until(LoopState::kRun));
  rig.step();
  ASSERT_EQ(rig.can.sent_count(), 2u);  // in Run: one command per drive, with its torque
  for (std::size_t i = 0; i < 2; ++i) EXPECT_EQ(rig.can.sent(i).data[4], kTorque);

  rig.error[1] = 7;  // drive 2 reports an error in its next status
  ASSERT_TRUE(rig.run_until(LoopState::kFault, 20));
  EXPECT_EQ(rig.loop.latched_fault(), Fault::kDriveReportsError);
  rig.loop.request_recovery();  // clear faults (the drive clears its error), enable, run
  EXPECT_TRUE(rig.run_until(LoopState::kRun));
}

}  // namespace
}  // namespace fj::own_drive_example
