#pragma once
// Worst-case length on the wire of a classic CAN frame, in bit times, for serialising frames on
// the simulated bus (SimCanBus) so that its load is physical.
//
// With worst-case bit stuffing (Davis, Burns, Bril, Lukkien 2007, "Controller Area Network (CAN)
// schedulability analysis: refuted, revisited and revised"), a frame with g bits exposed to
// stuffing (SOF, arbitration, control, data, CRC) and 13 bits that are not (CRC delimiter, ACK
// slot and delimiter, EOF, the 3-bit interframe space) takes
//   C = g + 13 + floor((g - 1) / 4),   g = 34 + 8 n (11-bit id) or 54 + 8 n (29-bit id).
// 11-bit id: DLC 0 -> 55, DLC 4 -> 95, DLC 8 -> 135 bits, the numbers of docs/can/protocol.md.
// An RTR frame carries no data field whatever its DLC.
#include <cstdint>

#include "fj/hal/can_frame.hpp"

namespace fj::sim {

constexpr std::uint32_t worst_case_frame_bits(const hal::CanFrame& f) {
  const std::uint32_t data_bytes =
      f.is_rtr() ? 0u : (f.dlc < hal::kMaxClassicDlc ? f.dlc : hal::kMaxClassicDlc);
  const std::uint32_t stuffed = (f.is_extended() ? 54u : 34u) + 8u * data_bytes;
  return stuffed + 13u + (stuffed - 1u) / 4u;
}

static_assert(worst_case_frame_bits(hal::CanFrame{0x1, 0, 0, {}, 0}) == 55);
static_assert(worst_case_frame_bits(hal::CanFrame{0x1, 0, 4, {}, 0}) == 95);
static_assert(worst_case_frame_bits(hal::CanFrame{0x1, 0, 8, {}, 0}) == 135);

// CAN arbitration priority: a smaller key wins the bus. Standard data frames beat standard
// remote frames of the same id, which beat any extended frame with the same 11-bit base id
// (SRR and IDE are recessive in the extended format).
constexpr std::uint64_t arbitration_key(const hal::CanFrame& f) {
  const std::uint64_t rtr = f.is_rtr() ? 1u : 0u;
  if (!f.is_extended()) return (std::uint64_t{f.id} << 21) | (rtr << 20);
  const std::uint64_t base = f.id >> 18;
  const std::uint64_t extension = f.id & 0x3FFFFu;
  return (base << 21) | (std::uint64_t{1} << 20) | (std::uint64_t{1} << 19) | (extension << 1) |
         rtr;
}

}  // namespace fj::sim
