// can-utils interop: frames typed with `cansend` (as a user would at a shell) arrive through
// SocketCanBus and are judged by the project's FrameDecoder: well-formed CANSimple frames are
// accepted with the right values, malformed ones rejected for the right reason.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <variant>

#include "fj/protocol/bus_layout.hpp"
#include "frame_decoder.hpp"
#include "vcan_fixture.hpp"

namespace {

using fj::hal::CanFrame;
using fj::hal::IoResult;
using fj::hal::SocketCanBus;
using fj::hal::SocketCanOptions;
using fj::protocol::RejectReason;

class CansendDecode : public ::testing::Test {
 protected:
  void SetUp() override {
    FJ_OPEN_OR_SKIP(rx_, SocketCanOptions{});
    FJ_NEED_TOOL("cansend", "can-utils");
  }

  // Runs `cansend IFACE spec` and decodes what arrives.
  fj::protocol::DecodedFrame cansend(const std::string& spec) {
    const std::string cmd = "cansend " + fj::test::can_iface() + " " + spec;
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    CanFrame f;
    EXPECT_EQ(fj::test::receive_within(rx_, f), IoResult::kOk) << "nothing arrived for " << spec;
    return decoder_.decode(f);
  }

  SocketCanBus rx_;
  fj::protocol::FrameDecoder<2> decoder_{fj::protocol::reference_two_joint_layout()};
};

TEST_F(CansendDecode, HeartbeatOfDriveZeroIsAccepted) {
  // axis_error 0, axis_state 8 (closed loop), no flags; the timestamp comes from the kernel.
  const auto d = cansend("001#0000000008000000");
  ASSERT_TRUE(d.accepted()) << describe(*d.reject_reason());
  const auto* hb = std::get_if<fj::protocol::HeartbeatMsg>(&d.content);
  ASSERT_NE(hb, nullptr);
  EXPECT_EQ(hb->joint, 0u);
  EXPECT_EQ(hb->heartbeat.axis_state, fj::protocol::odrive::AxisState::kClosedLoopControl);
  EXPECT_FALSE(hb->heartbeat.reports_error());
  EXPECT_GT(d.timestamp_ticks, 0u);
}

TEST_F(CansendDecode, EncoderEstimatesOfDriveOneCarryTheirFloats) {
  // Node 1, command 0x09 -> id 0x029; 1.5f = 0x3FC00000, -0.25f = 0xBE800000, little-endian.
  const auto d = cansend("029#0000C03F000080BE");
  const auto* est = std::get_if<fj::protocol::EncoderEstimatesMsg>(&d.content);
  ASSERT_NE(est, nullptr);
  EXPECT_EQ(est->joint, 1u);
  EXPECT_EQ(est->estimates.position_rev, 1.5f);
  EXPECT_EQ(est->estimates.velocity_rev_s, -0.25f);
}

TEST_F(CansendDecode, MalformedFramesAreRejectedForTheRightReason) {
  struct Case {
    const char* spec;
    RejectReason why;
  };
  const Case cases[] = {
      {"001#00000000", RejectReason::kWrongDlc},                 // heartbeat with 4 bytes
      {"009#0000C07F00000000", RejectReason::kNonFinite},        // position NaN
      {"009#R", RejectReason::kRtr},                             // a remote request
      {"00000009#0000C03F000080BE", RejectReason::kExtendedId},  // 29-bit id
      {"7FF#00", RejectReason::kUnknownId},
  };
  for (const Case& c : cases) {
    const auto d = cansend(c.spec);
    ASSERT_FALSE(d.accepted()) << c.spec;
    EXPECT_EQ(*d.reject_reason(), c.why) << c.spec << ": " << describe(*d.reject_reason());
  }
  EXPECT_EQ(decoder_.counters().of(RejectReason::kWrongDlc), 1u);
}

}  // namespace
