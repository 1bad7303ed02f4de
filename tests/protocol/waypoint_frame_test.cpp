// Waypoint frames (a host streaming the reference): the documented layout, the ids of each
// joint, a round trip, and every way a frame is refused.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "fj/protocol/link_encoder_frame.hpp"
#include "fj/protocol/waypoint_frame.hpp"

namespace fj::protocol::waypoint {
namespace {

TEST(ProtocolWaypoint, LayoutMatchesTheDocumentedBytes) {
  const hal::CanFrame f = encode(kDefaultNodeId, Waypoint{2, 0x01020304u, 1.5f});
  EXPECT_EQ(f.id, 0x6D2u);  // 0x36 << 5 | 0x10 + 2
  EXPECT_EQ(f.dlc, 8);
  EXPECT_EQ(f.flags, 0);
  const std::array<std::uint8_t, 8> want{0x04, 0x03, 0x02, 0x01, 0x00, 0x00, 0xC0, 0x3F};  // 1.5f = 0x3FC00000
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], want[i]) << "byte " << i;
}

TEST(ProtocolWaypoint, EachJointHasItsOwnIdAndNoneIsALinkEncoders) {
  for (int j = 0; j < kMaxJoints; ++j) {
    const std::uint32_t id = can_id(kDefaultNodeId, static_cast<std::uint8_t>(j));
    EXPECT_EQ(joint_of(id, kDefaultNodeId, kMaxJoints), j);
    EXPECT_EQ(joint_of(id, kDefaultNodeId, j), -1) << "a stream of " << j << " joints has no joint " << j;
    EXPECT_EQ(joint_of(id, 0x35, kMaxJoints), -1);
    for (unsigned node = 0; node <= 0x3F; ++node)
      EXPECT_NE(id, link::state_can_id(static_cast<std::uint8_t>(node)));
    // Bit 10 set: no CANSimple drive (nodes 0x00..0x1F) has this id; below 0x6E0: none of CiA
    // 301's reserved ids (SDO 0x581..0x67F, 0x6E0, heartbeat and LSS 0x701..0x7FF).
    EXPECT_NE(id & 0x400u, 0u);
    EXPECT_TRUE(id < 0x581u || (id > 0x67Fu && id < 0x6E0u));
  }
}

TEST(ProtocolWaypoint, RoundTripsEveryField) {
  for (const Waypoint w : {Waypoint{0, 0, 0.0f}, Waypoint{6, 0xFFFFFFFFu, -3.1415927f},
                           Waypoint{1, 12345, 1e-7f}, Waypoint{3, 7, -0.0f}}) {
    const auto d = decode(encode(kDefaultNodeId, w), kDefaultNodeId, 7);
    ASSERT_NE(d.get(), nullptr);
    EXPECT_EQ(*d.get(), w);
  }
}

TEST(ProtocolWaypoint, RefusesWhatIsNotAWaypointOfThisStream) {
  const hal::CanFrame good = encode(kDefaultNodeId, Waypoint{1, 10, 0.5f});
  auto why = [](const hal::CanFrame& f, int joints = 2) {
    const auto d = decode(f, kDefaultNodeId, joints);
    EXPECT_EQ(d.get(), nullptr);
    return d.reason();
  };
  hal::CanFrame f = good;
  f.dlc = 7;
  EXPECT_EQ(why(f), RejectReason::kWrongDlc);
  f = good;
  f.flags = hal::kCanFlagRtr;
  EXPECT_EQ(why(f), RejectReason::kRtr);
  f = good;
  f.flags = hal::kCanFlagExtended;
  EXPECT_EQ(why(f), RejectReason::kExtendedId);
  EXPECT_EQ(why(good, 1), RejectReason::kUnknownId);  // joint 1 of a one-joint stream
  EXPECT_EQ(why(encode(0x35, Waypoint{1, 10, 0.5f})), RejectReason::kUnknownId);
  for (const float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                          -std::numeric_limits<float>::infinity()})
    EXPECT_EQ(why(encode(kDefaultNodeId, Waypoint{0, 10, bad})), RejectReason::kNonFinite);
  EXPECT_EQ(why(encode(kDefaultNodeId, Waypoint{0, 10, 1.0001e4f})), RejectReason::kOutOfRange);
  EXPECT_NE(decode(encode(kDefaultNodeId, Waypoint{0, 10, -1.0e4f}), kDefaultNodeId, 2).get(), nullptr);
}

}  // namespace
}  // namespace fj::protocol::waypoint
