#pragma once
// Who is on the bus: per joint, the drive's node id (in its protocol's numbering: the DriveBus
// checks its range, e.g. CANSimple 0x00..0x1F, CANopen 1..127) and the link encoder's config.
// Statically sized by the number of joints; validated once at start-up.
#include <array>
#include <cstddef>
#include <cstdint>

#include "fj/config_status.hpp"
#include "fj/protocol/link_encoder_config.hpp"
#include "fj/protocol/waypoint_frame.hpp"

namespace fj::protocol {

template <std::size_t N>
struct BusLayout {
  static_assert(N >= 1 && N <= 31, "one drive and one link encoder per joint, 31 node ids each");

  std::array<std::uint8_t, N> drive_node_ids{};
  std::array<link::LinkEncoderConfig, N> link_encoders{};
  // The node a host streams waypoints from (fj/protocol/waypoint_frame.hpp), when the loop
  // takes a streamed reference (FirmwareLoop::take_waypoints).
  std::uint8_t waypoint_node_id = waypoint::kDefaultNodeId;

  constexpr ConfigStatus validate() const {
    if (waypoint_node_id < link::kFirstNodeId || waypoint_node_id > link::kLastNodeId)
      return {ConfigError::kOutOfRange, "bus.waypoint_node_id"};  // the flexjoint node range
    for (std::size_t j = 0; j < N; ++j) {
      const ConfigStatus link_status = link_encoders[j].validate();
      if (!link_status.ok()) return link_status;
      for (std::size_t k = 0; k < j; ++k) {
        if (drive_node_ids[k] == drive_node_ids[j])
          return {ConfigError::kOutOfRange, "bus.drive_node_ids (duplicate)"};
        if (link_encoders[k].node_id == link_encoders[j].node_id)
          return {ConfigError::kOutOfRange, "bus.link_encoders.node_id (duplicate)"};
      }
    }
    return {};
  }
};

// The two-joint ODrive bus described by docs/can/flexjoint.dbc: drives on nodes 0 and 1, link
// encoders on nodes 0x20 and 0x21 (14-bit single-turn, the config defaults).
constexpr BusLayout<2> reference_two_joint_layout() {
  BusLayout<2> layout;
  layout.drive_node_ids = {0x00, 0x01};
  layout.link_encoders[0].node_id = 0x20;
  layout.link_encoders[1].node_id = 0x21;
  return layout;
}

}  // namespace fj::protocol
