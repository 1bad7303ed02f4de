#pragma once
// CAN_RAW_FILTER entries for the ids the firmware loop decodes: the state frame of each link
// encoder and, per drive, every CANSimple command of its node (node << 5 | cmd, cmd 0..31) or
// the CANopen ids a CiA 402 drive sends (TPDO1, TPDO2, EMCY, heartbeat, and its SDO answers
// 0x580 + node, which only a boot by SDO asks for: hardware.cia402_boot). Frames outside these
// never reach the loop (the kernel drops them); frames inside that are malformed reach the
// decoder and are counted as rejected.
#include <cstddef>
#include <vector>

#include "fj/hal/socketcan/socket_can_options.hpp"
#include "fj/protocol/bus_layout.hpp"
#include "fj/protocol/canopen_sdo.hpp"
#include "fj/protocol/cia402.hpp"
#include "fj/protocol/link_encoder_frame.hpp"
#include "fj/protocol/waypoint_frame.hpp"
#include "fj/sim/drive_protocol.hpp"

namespace fj::sim::hil {

template <std::size_t N>
std::vector<hal::CanIdFilter> controller_filters(const protocol::BusLayout<N>& layout,
                                                 DriveProtocol drives = DriveProtocol::kCanSimple) {
  namespace co = protocol::cia402;
  std::vector<hal::CanIdFilter> f;
  for (std::size_t j = 0; j < N; ++j) {
    const std::uint8_t node = layout.drive_node_ids[j];
    if (drives == DriveProtocol::kCia402) {
      for (const std::uint32_t id : {co::cob_id_tpdo1(node), co::cob_id_tpdo2(node), co::cob_id_emcy(node),
                                     co::cob_id_heartbeat(node), protocol::canopen::cob_id_sdo_tx(node)})
        f.push_back(hal::CanIdFilter{id, 0x7FF, false});
    } else {
      f.push_back(hal::CanIdFilter{static_cast<std::uint32_t>(node) << 5, 0x7E0, false});
    }
    f.push_back(hal::CanIdFilter{protocol::link::state_can_id(layout.link_encoders[j].node_id), 0x7FF, false});
  }
  return f;
}

// The waypoint frames of a streamed reference (every joint's id of the layout's stream node:
// node << 5 | 0x10..0x1F).
template <std::size_t N>
hal::CanIdFilter waypoint_filter(const protocol::BusLayout<N>& layout) {
  return hal::CanIdFilter{protocol::waypoint::can_id(layout.waypoint_node_id, 0), 0x7F0, false};
}

}  // namespace fj::sim::hil
