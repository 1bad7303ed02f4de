#pragma once
// CAN_RAW_FILTER entries for the ids the firmware loop decodes: every CANSimple command of each
// drive node (node << 5 | cmd, cmd 0..31) and the state frame of each link encoder. Frames
// outside these never reach the loop (the kernel drops them); frames inside that are malformed
// reach the decoder and are counted as rejected.
#include <array>
#include <cstddef>

#include "fj/hal/socketcan/socket_can_options.hpp"
#include "fj/protocol/bus_layout.hpp"
#include "fj/protocol/link_encoder_frame.hpp"

namespace fj::sim::hil {

template <std::size_t N>
std::array<hal::CanIdFilter, 2 * N> controller_filters(const protocol::BusLayout<N>& layout) {
  std::array<hal::CanIdFilter, 2 * N> f{};
  for (std::size_t j = 0; j < N; ++j) {
    f[2 * j] = hal::CanIdFilter{static_cast<std::uint32_t>(layout.drive_node_ids[j]) << 5, 0x7E0, false};
    f[2 * j + 1] = hal::CanIdFilter{protocol::link::state_can_id(layout.link_encoders[j].node_id), 0x7FF, false};
  }
  return f;
}

}  // namespace fj::sim::hil
