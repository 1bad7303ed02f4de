// The decoder front-end: classification of every message of the bus by id, and every class of
// malformed frame rejected with its reason and counted, never handed out as a value.
#include <gtest/gtest.h>

#include <cstdint>
#include <variant>
#include <vector>

#include "alloc_trap.hpp"
#include "frame_decoder.hpp"
#include "fj/protocol/odrive_drive_bus.hpp"
#include "frame_helpers.hpp"

namespace fj::protocol {
namespace {

using fj::test::kInf;
using fj::test::kNaN;

constexpr BusLayout<2> kLayout = reference_two_joint_layout();

TEST(ProtocolFrameDecoder, ReferenceLayoutIsValidAndBadLayoutsAreRefused) {
  EXPECT_TRUE(kLayout.validate().ok());
  BusLayout<2> dup = kLayout;
  dup.drive_node_ids = {3, 3};
  EXPECT_EQ(dup.validate().error, ConfigError::kOutOfRange);
  BusLayout<2> link_dup = kLayout;
  link_dup.link_encoders[1].node_id = link_dup.link_encoders[0].node_id;
  EXPECT_FALSE(link_dup.validate().ok());
  // The drives' id range is their protocol's: CANSimple drives stop below the link range.
  BusLayout<2> drive_in_link_range = kLayout;
  drive_in_link_range.drive_node_ids[1] = 0x20;
  EXPECT_TRUE(drive_in_link_range.validate().ok());
  EXPECT_EQ(odrive::OdriveDriveBus<2>(drive_in_link_range.drive_node_ids).config_status().error,
            ConfigError::kOutOfRange);
  EXPECT_TRUE(odrive::OdriveDriveBus<2>(kLayout.drive_node_ids).config_status().ok());
}

TEST(ProtocolFrameDecoder, ClassifiesEveryMessageToItsJoint) {
  FrameDecoder<2> dec(kLayout);
  hal::CanFrame hb =
      odrive::encode_heartbeat(1, {0, odrive::AxisState::kClosedLoopControl, 0, 0, 0});
  hb.timestamp_ticks = 777;
  const DecodedFrame d = dec.decode(hb);
  ASSERT_TRUE(d.accepted());
  EXPECT_EQ(d.timestamp_ticks, 777u);
  const auto* h = std::get_if<HeartbeatMsg>(&d.content);
  ASSERT_NE(h, nullptr);
  EXPECT_EQ(h->joint, 1u);
  EXPECT_EQ(h->heartbeat.axis_state, odrive::AxisState::kClosedLoopControl);

  const DecodedFrame de = dec.decode(*odrive::encode_encoder_estimates(0, {1.5f, -2.0f}));
  const auto* e = std::get_if<EncoderEstimatesMsg>(&de.content);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->joint, 0u);
  EXPECT_EQ(e->estimates.position_rev, 1.5f);

  const DecodedFrame dl = dec.decode(link::encode_link_encoder_state(0x21, {42, 7, 9, 0}));
  const auto* l = std::get_if<LinkEncoderMsg>(&dl.content);
  ASSERT_NE(l, nullptr);
  EXPECT_EQ(l->joint, 1u);
  EXPECT_EQ(l->state.position_counts, 42);

  const DecodedFrame dt = dec.decode(*odrive::encode_set_input_torque(1, 0.25f));
  const auto* t = std::get_if<TorqueCommandMsg>(&dt.content);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->joint, 1u);
  EXPECT_EQ(t->torque_Nm, 0.25f);

  const DecodedFrame da = dec.decode(odrive::encode_set_axis_state(0, odrive::AxisState::kIdle));
  const auto* a = std::get_if<AxisStateRequestMsg>(&da.content);
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->requested, odrive::AxisState::kIdle);

  EXPECT_TRUE(std::holds_alternative<EstopMsg>(dec.decode(odrive::encode_estop(0)).content));
  EXPECT_TRUE(
      std::holds_alternative<ClearErrorsMsg>(dec.decode(odrive::encode_clear_errors(1)).content));

  EXPECT_EQ(dec.counters().accepted, 7u);
  EXPECT_EQ(dec.counters().total_rejected(), 0u);
}

// One malformed frame per class; each must be rejected with exactly its reason and counted once.
struct Malformed {
  const char* what;
  hal::CanFrame frame;
  RejectReason reason;
};

std::vector<Malformed> malformed_frames() {
  std::vector<Malformed> v;
  const hal::CanFrame est = *odrive::encode_encoder_estimates(1, {1.0f, 2.0f});
  const hal::CanFrame link_ok = link::encode_link_encoder_state(0x20, {10, 10, 1, 0});
  hal::CanFrame f;

  f = est;
  f.dlc = 7;
  v.push_back({"estimates dlc 7 (short)", f, RejectReason::kWrongDlc});
  f = est;
  f.dlc = 9;
  v.push_back({"estimates dlc 9 (> 8)", f, RejectReason::kWrongDlc});
  f = *odrive::encode_set_input_torque(0, 1.0f);
  f.dlc = 5;
  v.push_back({"torque dlc 5 (long)", f, RejectReason::kWrongDlc});
  f = odrive::encode_heartbeat(0, {});
  f.dlc = 5;
  v.push_back({"heartbeat dlc 5 (short)", f, RejectReason::kWrongDlc});
  f = odrive::encode_estop(0);
  f.dlc = 1;
  v.push_back({"estop dlc 1 (long)", f, RejectReason::kWrongDlc});
  f = link_ok;
  f.dlc = 6;
  v.push_back({"link dlc 6 (short)", f, RejectReason::kWrongDlc});

  f = est;
  f.id = odrive::can_id(5, odrive::Cmd::kGetEncoderEstimates);
  v.push_back({"drive node 5 not on this bus", f, RejectReason::kUnknownId});
  f = est;
  f.id = odrive::can_id(1, static_cast<odrive::Cmd>(0x17));
  v.push_back({"CANSimple command not used here", f, RejectReason::kUnknownId});
  f = link_ok;
  f.id = link::state_can_id(0x25);
  v.push_back({"link node 0x25 not on this bus", f, RejectReason::kUnknownId});
  f = link_ok;
  f.id = 0x7FF;
  v.push_back({"id 0x7FF", f, RejectReason::kUnknownId});
  f = est;
  f.id = 0x809;
  v.push_back({"id wider than 11 bits", f, RejectReason::kUnknownId});

  for (const float bad : {kNaN, kInf, -kInf}) {
    f = est;
    put_f32_le<0>(f.data, bad);
    v.push_back({"estimates position non-finite", f, RejectReason::kNonFinite});
    f = est;
    put_f32_le<4>(f.data, bad);
    v.push_back({"estimates velocity non-finite", f, RejectReason::kNonFinite});
    f = *odrive::encode_set_input_torque(1, 0.0f);
    put_f32_le<0>(f.data, bad);
    v.push_back({"torque non-finite", f, RejectReason::kNonFinite});
  }

  f = link_ok;
  put_i32_le<0>(f.data, 16384);
  v.push_back({"link position above range", f, RejectReason::kOutOfRange});
  f = link_ok;
  put_i32_le<0>(f.data, -1);
  v.push_back({"link position below range", f, RejectReason::kOutOfRange});
  f = link_ok;
  put_i16_le<4>(f.data, link::kVelocityInvalidRaw);
  v.push_back({"link velocity sentinel", f, RejectReason::kOutOfRange});
  f = odrive::encode_set_axis_state(0, odrive::AxisState::kIdle);
  put_u32_le<0>(f.data, 256);
  v.push_back({"axis state > 255", f, RejectReason::kOutOfRange});
  f = link_ok;
  f.data[7] = link::kStatusSensorError;
  v.push_back({"link sensor error", f, RejectReason::kSensorError});

  f = est;
  f.flags = hal::kCanFlagRtr;
  f.dlc = 8;
  v.push_back({"RTR for encoder estimates", f, RejectReason::kRtr});
  f = est;
  f.flags = hal::kCanFlagFd | hal::kCanFlagBrs;  // ODrive's frames are classic CAN
  v.push_back({"CAN FD encoder estimates", f, RejectReason::kFdFormat});
  f = link_ok;
  f.flags = hal::kCanFlagBrs;  // BRS without FDF
  v.push_back({"link state with BRS but not FD", f, RejectReason::kFdFormat});
  f = est;
  f.flags = hal::kCanFlagRtr;
  f.dlc = 0;
  v.push_back({"RTR dlc 0", f, RejectReason::kRtr});
  f = est;
  f.flags = hal::kCanFlagExtended;
  v.push_back({"extended id, same number", f, RejectReason::kExtendedId});
  f = est;
  f.flags = hal::kCanFlagExtended;
  f.id = 0x1ABC'DE09;
  v.push_back({"extended 29-bit id", f, RejectReason::kExtendedId});
  f = est;
  f.flags = hal::kCanFlagError;
  v.push_back({"error frame", f, RejectReason::kErrorFrame});
  f = est;
  f.flags = hal::kCanFlagError | hal::kCanFlagRtr | hal::kCanFlagExtended;
  v.push_back({"error frame with every flag", f, RejectReason::kErrorFrame});
  return v;
}

TEST(ProtocolFrameDecoder, EveryClassOfMalformedFrameIsRejectedWithItsReasonAndCounted) {
  FrameDecoder<2> dec(kLayout);
  RejectCounters expected;
  for (const Malformed& m : malformed_frames()) {
    const DecodedFrame d = dec.decode(m.frame);
    ASSERT_FALSE(d.accepted()) << m.what;
    ASSERT_NE(d.reject_reason(), nullptr) << m.what;
    EXPECT_EQ(*d.reject_reason(), m.reason)
        << m.what << ": got " << describe(*d.reject_reason()) << ", want " << describe(m.reason);
    expected.count_rejected(m.reason);
    EXPECT_EQ(dec.counters(), expected) << m.what;  // exactly one counter moved, by one
  }
  // kImplausible is the loop's check of decoded values (tests/loop), not a frame's.
  for (std::size_t r = 0; r < kRejectReasonCount; ++r) {
    if (static_cast<RejectReason>(r) == RejectReason::kImplausible) continue;
    EXPECT_GT(expected.rejected[r], 0u)
        << "no test frame for reason " << describe(static_cast<RejectReason>(r));
  }
  EXPECT_EQ(dec.counters().accepted, 0u);
  dec.reset_counters();
  EXPECT_EQ(dec.counters(), RejectCounters{});
}

TEST(ProtocolFrameDecoder, ADifferentLayoutMapsNodesToJoints) {
  BusLayout<3> layout;
  layout.drive_node_ids = {0x10, 0x04, 0x1F};
  layout.link_encoders[0].node_id = 0x3E;
  layout.link_encoders[1].node_id = 0x22;
  layout.link_encoders[2].node_id = 0x20;
  ASSERT_TRUE(layout.validate().ok());
  const DecodedFrame d = classify(odrive::encode_heartbeat(0x1F, {}), layout);
  ASSERT_TRUE(std::holds_alternative<HeartbeatMsg>(d.content));
  EXPECT_EQ(std::get<HeartbeatMsg>(d.content).joint, 2u);
  const DecodedFrame l = classify(link::encode_link_encoder_state(0x3E, {}), layout);
  ASSERT_TRUE(std::holds_alternative<LinkEncoderMsg>(l.content));
  EXPECT_EQ(std::get<LinkEncoderMsg>(l.content).joint, 0u);
  EXPECT_EQ(*classify(odrive::encode_heartbeat(0, {}), layout).reject_reason(),
            RejectReason::kUnknownId);
}

TEST(ProtocolFrameDecoder, CountersSaturateInsteadOfWrapping) {
  RejectCounters c;
  c.rejected[static_cast<std::size_t>(RejectReason::kNonFinite)] = UINT32_MAX - 1;
  c.count_rejected(RejectReason::kNonFinite);
  c.count_rejected(RejectReason::kNonFinite);
  EXPECT_EQ(c.of(RejectReason::kNonFinite), UINT32_MAX);
  c.count_rejected(RejectReason::kRtr);
  EXPECT_EQ(c.total_rejected(), UINT32_MAX);
  c.accepted = UINT32_MAX;
  c.count_accepted();
  EXPECT_EQ(c.accepted, UINT32_MAX);
}

TEST(ProtocolFrameDecoder, DecodingAllocatesNothing) {
  FrameDecoder<2> dec(kLayout);
  const auto bad = malformed_frames();  // built before the scope: the vector allocates
  const hal::CanFrame good[] = {*odrive::encode_encoder_estimates(0, {1.0f, 1.0f}),
                                link::encode_link_encoder_state(0x21, {1, 1, 1, 0}),
                                odrive::encode_heartbeat(1, {})};
  fj::test::NoHeapScope no_heap;
  for (int i = 0; i < 100; ++i) {
    for (const auto& m : bad) (void)dec.decode(m.frame);
    for (const auto& g : good) (void)dec.decode(g);
  }
  EXPECT_EQ(no_heap.allocations(), 0u);
  EXPECT_EQ(dec.counters().accepted, 300u);
}

}  // namespace
}  // namespace fj::protocol
