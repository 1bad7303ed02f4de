// StaticCanBus: the fixed-storage ideal wire (delivery, filters, overruns, capacity), and the
// HardwareRig on it against the same rig on SimCanBus's ideal wire, frame for frame and bit for
// bit, without touching the heap.
#include <gtest/gtest.h>

#include <cstdint>
#include <numbers>
#include <variant>
#include <vector>

#include "alloc_trap.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "frame_decoder.hpp"
#include "fj/protocol/odrive_cansimple.hpp"
#include "fj/sim/hardware_rig.hpp"
#include "fj/sim/static_can_bus.hpp"
#include "sim_hw_helpers.hpp"

namespace fj::sim {
namespace {

namespace odrive = protocol::odrive;
using fj::test::data_frame;
using fj::test::drain;
using Arm2 = TwoLinkPlanarArm<double>;
using SmallBus = StaticCanBus<3, 4>;

TEST(StaticCanBus, DeliversToEveryOtherAcceptingEndpointInSendOrder) {
  SmallBus bus;
  auto& a = bus.attach("a");
  auto& b = bus.attach("b");
  auto& c = bus.attach("c");
  bus.set_acceptance_filter(c, 0x020, 0x7E0);  // c takes only ids 0x020..0x03F
  bus.advance_to(250);
  ASSERT_EQ(a.send(data_frame(0x021, 8, 1)), hal::IoResult::kOk);
  ASSERT_EQ(a.send(data_frame(0x001, 4, 2)), hal::IoResult::kOk);
  bus.advance_to(100);  // earlier: ignored, time never goes back
  ASSERT_EQ(b.send(data_frame(0x022, 2, 3)), hal::IoResult::kOk);

  EXPECT_TRUE(drain(a).size() == 1u);  // b's frame only: never its own
  const auto at_b = drain(b);
  ASSERT_EQ(at_b.size(), 2u);
  EXPECT_EQ(at_b[0].data[0], 1);
  EXPECT_EQ(at_b[1].data[0], 2);
  EXPECT_EQ(at_b[0].timestamp_ticks, 250u);
  const auto at_c = drain(c);
  ASSERT_EQ(at_c.size(), 2u);  // 0x021 and 0x022, not 0x001
  EXPECT_EQ(at_c[0].id, 0x021u);
  EXPECT_EQ(at_c[1].id, 0x022u);
  EXPECT_EQ(a.counters().tx_sent, 2u);
  EXPECT_EQ(bus.now_us(), 250u);
}

TEST(StaticCanBus, AFullQueueLosesFramesAndCountsThem) {
  SmallBus bus;
  auto& tx = bus.attach("tx");
  auto& rx = bus.attach("rx");
  auto& off = bus.attach("off");
  bus.set_receive_enabled(off, false);
  for (std::uint8_t i = 0; i < 6; ++i) ASSERT_EQ(tx.send(data_frame(0x10, 1, i)), hal::IoResult::kOk);
  EXPECT_EQ(rx.rx_pending(), 4u);
  EXPECT_EQ(rx.rx_overrun_count(), 2u);
  EXPECT_EQ(off.rx_pending(), 0u);
  EXPECT_EQ(off.rx_overrun_count(), 0u);
  const auto got = drain(rx);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got.front().data[0], 0);  // the oldest kept, the newest lost
  EXPECT_EQ(got.back().data[0], 3);
  // The queue works again after draining (indices wrap past the depth).
  ASSERT_EQ(tx.send(data_frame(0x10, 1, 9)), hal::IoResult::kOk);
  hal::CanFrame f;
  ASSERT_EQ(rx.receive(f), hal::IoResult::kOk);
  EXPECT_EQ(f.data[0], 9);
  EXPECT_EQ(rx.receive(f), hal::IoResult::kBusy);
}

TEST(StaticCanBus, RefusesMalformedFramesAndTooManyEndpoints) {
  SmallBus bus;
  auto& a = bus.attach("a");
  auto& b = bus.attach("b");
  hal::CanFrame bad = data_frame(0x10, 9);  // DLC 9 is not classic CAN
  EXPECT_EQ(a.send(bad), hal::IoResult::kError);
  EXPECT_EQ(a.counters().tx_errors, 1u);
  EXPECT_EQ(b.rx_pending(), 0u);
  EXPECT_TRUE(bus.config_status().ok());
  bus.attach("c");
  auto& d = bus.attach("d");  // one too many
  EXPECT_FALSE(bus.config_status().ok());
  EXPECT_EQ(bus.attach_overflows(), 1u);
  EXPECT_EQ(d.send(data_frame(0x10, 1)), hal::IoResult::kError);  // detached: nobody hears it
  EXPECT_EQ(b.rx_pending(), 0u);
  ASSERT_EQ(a.send(data_frame(0x11, 1)), hal::IoResult::kOk);
  hal::CanFrame f;
  EXPECT_EQ(d.receive(f), hal::IoResult::kBusy);
}

// A host that arms the drives and closes a PD loop on what it decodes: both buses must deliver
// the same frames at the same times for the two runs to agree bit for bit.
template <class Bus, class Endpoint>
std::vector<hal::CanFrame> run_rig(Bus& bus, Endpoint& host, PlantState<double, 2>& final_state,
                                   std::size_t& allocations) {
  const Plant<Arm2> plant(Arm2::from_physical(TwoLinkPhysicalParams<double>{}),
                          PlantOptions<double, 2>{});
  PlantState<double, 2> x0;
  x0.ql_rad << 0.6, -0.4;
  x0.qm_rad = plant.static_motor_position(x0.ql_rad);
  const HardwareRigOptions<2> opt = reference_two_joint_rig_options();
  HardwareRig<Arm2, Bus> rig(bus, plant, x0, opt);
  EXPECT_TRUE(rig.config_status().ok());
  std::vector<hal::CanFrame> seen;
  seen.reserve(20000);
  for (std::size_t j = 0; j < 2; ++j)
    EXPECT_EQ(host.send(odrive::encode_set_axis_state(opt.layout.drive_node_ids[j],
                                                      odrive::AxisState::kClosedLoopControl)),
              hal::IoResult::kOk);
  Vec<double, 2> ql = x0.ql_rad;
  const fj::test::NoHeapScope no_heap;
  for (int k = 0; k < 2000; ++k) {
    hal::CanFrame f;
    while (host.receive(f) == hal::IoResult::kOk) {
      if (seen.size() < seen.capacity()) seen.push_back(f);
      const protocol::DecodedFrame d = protocol::classify(f, opt.layout);
      if (const auto* m = std::get_if<protocol::LinkEncoderMsg>(&d.content)) {
        const auto& wire = opt.layout.link_encoders[m->joint];
        ql(static_cast<int>(m->joint)) =
            (m->state.position_counts - wire.zero_offset_counts) * 2.0 * std::numbers::pi /
            wire.counts_per_rev;
      }
    }
    const Vec<double, 2> tau_Nm = plant.model().gravity(ql) + 2.0 * (Vec<double, 2>(0.2, 0.1) - ql);
    for (std::size_t j = 0; j < 2; ++j) {
      const float motor_Nm = opt.drives[j].conversion.motor_torque_Nm(tau_Nm(static_cast<int>(j)));
      EXPECT_EQ(host.send(*odrive::encode_set_input_torque(opt.layout.drive_node_ids[j], motor_Nm)),
                hal::IoResult::kOk);
    }
    rig.advance(1000);
  }
  allocations = no_heap.allocations();
  final_state = rig.state();
  return seen;
}

TEST(StaticCanBus, TheRigOnItMatchesTheRigOnSimCanBusBitForBitWithoutHeap) {
  SimCanBus sim(fj::test::ideal_bus());
  SimCanEndpoint& sim_host = sim.attach("firmware");
  StaticCanBus<5, 32> fixed;
  auto& fixed_host = fixed.attach("firmware");
  PlantState<double, 2> x_sim, x_fixed;
  std::size_t alloc_sim = 0, alloc_fixed = 0;
  const auto frames_sim = run_rig(sim, sim_host, x_sim, alloc_sim);
  const auto frames_fixed = run_rig(fixed, fixed_host, x_fixed, alloc_fixed);
  ASSERT_GT(frames_sim.size(), 7000u);  // 2 s of heartbeats, estimates and link frames
  ASSERT_EQ(frames_fixed.size(), frames_sim.size());
  for (std::size_t i = 0; i < frames_sim.size(); ++i) {
    ASSERT_TRUE(frames_fixed[i] == frames_sim[i]) << "frame " << i;
    ASSERT_EQ(frames_fixed[i].timestamp_ticks, frames_sim[i].timestamp_ticks) << "frame " << i;
  }
  EXPECT_EQ(x_fixed.ql_rad, x_sim.ql_rad);
  EXPECT_EQ(x_fixed.qm_rad, x_sim.qm_rad);
  EXPECT_EQ(x_fixed.dql_rad_s, x_sim.dql_rad_s);
  EXPECT_EQ(x_fixed.dqm_rad_s, x_sim.dqm_rad_s);
  EXPECT_GT((x_fixed.ql_rad - Vec<double, 2>(0.6, -0.4)).cwiseAbs().maxCoeff(), 0.05);  // moved
  EXPECT_EQ(alloc_fixed, 0u);
  EXPECT_GT(alloc_sim, 0u);  // the trap sees SimCanBus's deque: it is armed
  EXPECT_EQ(fixed_host.rx_overrun_count(), 0u);
}

}  // namespace
}  // namespace fj::sim
