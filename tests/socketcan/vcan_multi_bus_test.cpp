// hal::MultiCanBus over two real SocketCAN interfaces (vcan0 and vcan1; ctest runs this through
// `toolchain/with-vcan --iface vcan0 --iface vcan1`): each drive's frames leave on its joint's
// interface only, SYNC-like broadcasts on both, and what either interface receives reaches the
// loop. vcan delivers a frame to the other sockets inside send(), so "did not arrive" is checked
// with one non-blocking receive right after the send, not with a timeout.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "fj/hal/multi_can_bus.hpp"
#include "fj/protocol/odrive_cansimple.hpp"
#include "fj/protocol/odrive_drive_bus.hpp"
#include "vcan_fixture.hpp"

namespace {

using fj::hal::CanFrame;
using fj::hal::IoResult;
using fj::hal::MultiCanBus;
using fj::hal::SocketCanBus;
using fj::hal::SocketCanOptions;
using fj::test::data_frame;
using fj::test::receive_within;
namespace odrive = fj::protocol::odrive;

std::string second_iface() {
  const char* env = std::getenv("FJ_TEST_CAN_IFACE2");
  return env != nullptr && env[0] != '\0' ? env : "vcan1";
}

// The second interface, as FJ_OPEN_OR_SKIP opens the first (ctest brings up both:
// with-vcan --iface vcan0 --iface vcan1).
#define FJ_OPEN_SECOND_OR_SKIP(bus) FJ_OPEN_IFACE_OR_SKIP(bus, second_iface(), SocketCanOptions{})

TEST(SocketCanMultiBus, EachDrivesFramesLeaveOnItsInterfaceAndBothInterfacesAreHeard) {
  SocketCanBus fw0, fw1, peer0, peer1;
  FJ_OPEN_OR_SKIP(fw0, SocketCanOptions{});
  FJ_OPEN_OR_SKIP(peer0, SocketCanOptions{});
  FJ_OPEN_SECOND_OR_SKIP(fw1);
  FJ_OPEN_SECOND_OR_SKIP(peer1);

  MultiCanBus<2> buses({&fw0, &fw1});
  const odrive::OdriveDriveBus<2> drives({0, 1});
  fj::hal::route_drives(buses, drives, {0, 1});
  ASSERT_TRUE(buses.config_status().ok());

  CanFrame got;
  // Drive 0's torque on vcan0 only; drive 1's on the second interface only.
  const std::uint32_t torque0 = odrive::can_id(0, odrive::Cmd::kSetInputTorque);
  const std::uint32_t torque1 = odrive::can_id(1, odrive::Cmd::kSetInputTorque);
  ASSERT_EQ(buses.send(data_frame(torque0, 4, 0x11)), IoResult::kOk);
  ASSERT_EQ(receive_within(peer0, got), IoResult::kOk);
  EXPECT_EQ(got.id, torque0);
  EXPECT_EQ(peer1.receive(got), IoResult::kBusy) << "drive 0's frame reached the other bus";
  ASSERT_EQ(buses.send(data_frame(torque1, 4, 0x22)), IoResult::kOk);
  ASSERT_EQ(receive_within(peer1, got), IoResult::kOk);
  EXPECT_EQ(got.id, torque1);
  EXPECT_EQ(peer0.receive(got), IoResult::kBusy) << "drive 1's frame reached the other bus";
  // An id of no drive (a CANopen SYNC would be one) goes out on both.
  ASSERT_EQ(buses.send(data_frame(0x080, 0)), IoResult::kOk);
  ASSERT_EQ(receive_within(peer0, got), IoResult::kOk);
  EXPECT_EQ(got.id, 0x080u);
  ASSERT_EQ(receive_within(peer1, got), IoResult::kOk);
  EXPECT_EQ(got.id, 0x080u);

  // Feedback from either interface reaches the loop; one on the wrong bus is counted.
  const std::uint32_t est0 = odrive::can_id(0, odrive::Cmd::kGetEncoderEstimates);
  const std::uint32_t est1 = odrive::can_id(1, odrive::Cmd::kGetEncoderEstimates);
  ASSERT_EQ(peer0.send(data_frame(est0, 8, 0x33)), IoResult::kOk);
  ASSERT_EQ(peer1.send(data_frame(est1, 8, 0x44)), IoResult::kOk);
  bool seen0 = false, seen1 = false;
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(receive_within(buses, got), IoResult::kOk);
    seen0 = seen0 || (got.id == est0 && got.data[0] == 0x33);
    seen1 = seen1 || (got.id == est1 && got.data[0] == 0x44);
  }
  EXPECT_TRUE(seen0 && seen1);
  EXPECT_EQ(buses.misrouted_frames(), 0u);
  ASSERT_EQ(peer0.send(data_frame(est1, 8, 0x55)), IoResult::kOk);  // drive 1 wired to bus 0
  ASSERT_EQ(receive_within(buses, got), IoResult::kOk);
  EXPECT_EQ(got.id, est1);
  EXPECT_EQ(buses.misrouted_frames(), 1u);
  EXPECT_EQ(buses.receive(got), IoResult::kBusy);
}

}  // namespace
