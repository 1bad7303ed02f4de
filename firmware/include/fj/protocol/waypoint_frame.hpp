#pragma once
// The frame a host (a planner) streams the reference in: one joint's position at one waypoint.
//
// id  = node_id << 5 | (0x10 + joint), node_id the stream's node (BusLayout::waypoint_node_id,
//       in the flexjoint node range 0x20..0x3E, default 0x36: ids 0x6D0..0x6DF), joint 0..15.
//       The default is chosen so that no drive can read these ids as its own: a CANSimple drive
//       never has bit 10 set (nodes 0x00..0x1F), node 0x3F is ODrive 0.6's broadcast address
//       (0x7F6 would reboot every drive), and 0x6D0..0x6DF lie outside every CANopen id the CiA
//       301 predefined connection set reserves (0x581..0x67F SDO, 0x6E0, 0x701..0x7FF). DLC 8:
// A waypoint is complete when every joint's frame of the same index has arrived
// (fj/trajectory/waypoint_assembler.hpp); the order of the joints' frames is free.
//
// Why float32 and not integer counts (as the link encoders send): a reference has no sensor
// resolution to preserve, and binary32 resolves 1.2e-7 rad below 2 rad (half an ulp), which
// keeps the on-board reference within 1e-6 rad of the host's curve; the decoder rejects a
// non-finite value. Why an index and not a time stamp in microseconds: the reference needs
// waypoints on a uniform grid, and an integer index makes duplicates and gaps exact.
#include <cstdint>

#include "fj/hal/can_frame.hpp"
#include "fj/protocol/byte_order.hpp"
#include "fj/protocol/reject_reason.hpp"

namespace fj::protocol::waypoint {

inline constexpr std::uint8_t kDefaultNodeId = 0x36;
inline constexpr std::uint8_t kCmdBase = 0x10;
inline constexpr std::uint8_t kMaxJoints = 16;
inline constexpr std::uint8_t kDlc = 8;
// |position| beyond this is no joint's reference (1e4 rad is 1600 turns; 1e4 m of travel) and
// is rejected: it keeps the reference's prefilter and its fourth derivative (h^-4 = 1e8 at 10 ms)
// finite in float.
inline constexpr float kMaxAbsPosition = 1.0e4f;

constexpr std::uint32_t can_id(std::uint8_t node_id, std::uint8_t joint) {
  return (static_cast<std::uint32_t>(node_id & 0x3Fu) << 5) | ((kCmdBase + joint) & 0x1Fu);
}

// The joint a frame id addresses on `node_id`'s stream, or -1 when the id is none of its
// first `joints` ids.
constexpr int joint_of(std::uint32_t id, std::uint8_t node_id, int joints) {
  if ((id >> 5) != (node_id & 0x3Fu)) return -1;
  const int cmd = static_cast<int>(id & 0x1Fu);
  const int j = cmd - kCmdBase;
  return j >= 0 && j < joints ? j : -1;
}

struct Waypoint {
  std::uint8_t joint = 0;
  std::uint32_t index = 0;
  float position_rad = 0.0f;
  friend constexpr bool operator==(const Waypoint&, const Waypoint&) = default;
};

constexpr hal::CanFrame encode(std::uint8_t node_id, const Waypoint& w) {
  hal::CanFrame f;
  f.id = can_id(node_id, w.joint);
  f.dlc = kDlc;
  put_u32_le<0>(f.data, w.index);
  put_f32_le<4>(f.data, w.position_rad);
  return f;
}

// Validates frame kind, id (one of the first `joints` of `node_id`'s stream), DLC, that the
// position is finite (kNonFinite) and within kMaxAbsPosition (kOutOfRange).
constexpr Decoded<Waypoint> decode(const hal::CanFrame& f, std::uint8_t node_id, int joints) {
  RejectReason why{};
  const int j = joint_of(f.id, node_id, joints);
  if (!check_data_frame(f, j >= 0, kDlc, why)) return Decoded<Waypoint>::reject(why);
  Waypoint w;
  w.joint = static_cast<std::uint8_t>(j);
  w.index = get_u32_le<0>(f.data);
  w.position_rad = get_f32_le<4>(f.data);
  if (!is_finite_f32(w.position_rad)) return Decoded<Waypoint>::reject(RejectReason::kNonFinite);
  if (!(w.position_rad >= -kMaxAbsPosition && w.position_rad <= kMaxAbsPosition))
    return Decoded<Waypoint>::reject(RejectReason::kOutOfRange);
  return Decoded<Waypoint>::accept(w);
}

}  // namespace fj::protocol::waypoint
